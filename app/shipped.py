"""Where the shipped protocols, trajectories and rig files are.

In a checkout (and an editable install) they are the folders beside the `app` package; a wheel carries
copies inside the package, `app/_shipped/<name>/` (setup.py puts them there), so `teleop demo` and
`--rig loopback` work from a plain `pip install`.
"""

from __future__ import annotations

from pathlib import Path

SHIPPED: tuple[str, ...] = ("protocols", "trajectories", "rigs")
_PACKAGE = Path(__file__).resolve().parent


def shipped_dir(name: str) -> Path:
    """The folder of shipped `name` files (`protocols`, `trajectories` or `rigs`)."""
    if name not in SHIPPED:
        raise ValueError(f"shipped folder {name!r}: use one of {', '.join(SHIPPED)}")
    packaged = _PACKAGE / "_shipped" / name
    return packaged if packaged.is_dir() else _PACKAGE.parent / name
