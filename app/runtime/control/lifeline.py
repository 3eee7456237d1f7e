"""The control process's small OS-facing helpers (app/runtime/control/process.py uses them).

- `arm_parent_death_signal`: the kernel tells the control process at once when the GUI dies
  (Linux `prctl(PR_SET_PDEATHSIG)`), instead of the loop polling `getppid()`;
- `save_trace`: a tick trace (`realtime.TickTrace`) as an .npz file (TELEOP_TICK_TRACE).
"""

from __future__ import annotations

import signal

from app.runtime.control.realtime import TickTrace

GUI_DEATH_SIGNAL = signal.SIGRTMIN + 2
"""The signal the kernel sends the control process when the GUI dies (PR_SET_PDEATHSIG)."""
_PR_SET_PDEATHSIG = 1


def arm_parent_death_signal(sig: int = GUI_DEATH_SIGNAL) -> bool:
    """Ask the kernel to send `sig` when our parent dies (Linux prctl PR_SET_PDEATHSIG): the signal comes
    as the GUI's exit reaches the kernel, with no polling; False where there is no such call."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False



def save_trace(trace: TickTrace, path: str) -> None:
    import numpy as np

    n = trace.n
    np.savez(path, entry_early_s=np.frombuffer(trace.entry_early, dtype=float)[:n].copy(),
             wake_late_s=np.frombuffer(trace.wake_late, dtype=float)[:n].copy())
