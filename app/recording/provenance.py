"""Where a session file came from: software, commit, libraries, host (root attributes, format v2).

`provenance()` is computed once per session (a `git` call at most; never in the 1 kHz path). Every
value is a plain `str`; what cannot be known is `"unknown"` (a commit outside a git checkout, Qt in a
headless install without PySide6).
"""

from __future__ import annotations

import functools
import platform
import socket
import subprocess
import sys
from pathlib import Path

import app

UNKNOWN = "unknown"
_ROOT = Path(app.__file__).resolve().parents[1]


def _git(*args: str) -> str | None:
    try:
        done = subprocess.run(["git", "-C", str(_ROOT), *args], capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() if done.returncode == 0 else None


def _commit() -> tuple[str, str]:
    """(commit hash, "true"/"false" dirty) of the checkout the package runs from, or unknown."""
    if not (_ROOT / ".git").exists():
        return UNKNOWN, UNKNOWN
    head = _git("rev-parse", "HEAD")
    if not head:
        return UNKNOWN, UNKNOWN
    status = _git("status", "--porcelain", "--untracked-files=no")
    return head, UNKNOWN if status is None else ("true" if status else "false")


def _version(module: str, attr: str = "__version__") -> str:
    try:
        mod = __import__(module, fromlist=["_"])
    except Exception:  # noqa: BLE001 - a missing or broken optional library is just unknown
        return UNKNOWN
    return str(getattr(mod, attr, UNKNOWN))


def _qt_version() -> str:
    """Qt's version when the GUI loaded it; else the installed PySide6's (headless runs load no Qt)."""
    core = sys.modules.get("PySide6.QtCore")
    if core is not None:
        return f"Qt {core.qVersion()} (PySide6 {_version('PySide6')})"
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"PySide6 {version('PySide6')} installed (Qt not loaded: headless)"
    except PackageNotFoundError:
        return UNKNOWN


@functools.cache
def provenance() -> dict[str, str]:
    """The provenance root attributes (docs/recording_format.md, "Root attributes")."""
    commit, dirty = _commit()
    import h5py
    import numpy

    return {
        "software_version": app.__version__,
        "software_commit": commit,
        "software_dirty": dirty,
        "python_version": platform.python_version(),
        "python_implementation": f"{platform.python_implementation()} {sys.version.split()[0]}",
        "numpy_version": numpy.__version__,
        "h5py_version": h5py.__version__,
        "hdf5_version": h5py.version.hdf5_version,
        "qt_version": _qt_version(),
        "host": socket.gethostname(),
        "platform": platform.platform(),
    }
