"""Wrist-exoskeleton teleoperation of an ankle-foot prosthesis (Welker et al.)."""

import os as _os

# One BLAS thread: the arrays here are small, and idle OpenBLAS worker threads spin on the core the
# 1 kHz loop needs (they showed as 8 % of a headless run's CPU). Must precede numpy's first import.
_os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

__version__ = "0.1.0"

# Which build of the hot path runs (compiled or the sources) is decided by the entry points — the
# command line (app/cli.py), the control process (app/runtime/control/process.py), the tests and
# benchmarks — with `app.compiled.use_fresh_build()`, before any hot-path module is imported.
