"""The checks every simulated-rig parameter group runs in `__post_init__` (finite, non-negative, bounded)."""

from __future__ import annotations

import math
from dataclasses import fields

from app.core.params import ParameterError


def _check(obj: object, signed: tuple[str, ...] = ()) -> None:
    """Every numeric field finite and non-negative (magnitudes), but the fields named in `signed` (a
    relative error that may be low as well as high: finite only, their class bounds them). None (an
    optional field left unset) is skipped."""
    for f in fields(obj):  # type: ignore[arg-type]
        v = getattr(obj, f.name)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        if not math.isfinite(v):
            raise ParameterError(f"{type(obj).__name__}.{f.name}: must be a finite number, got {v!r}")
        if v < 0 and f.name not in signed:
            raise ParameterError(f"{type(obj).__name__}.{f.name}: must not be negative, got {v!r}")


def _require(obj: object, name: str, ok: bool, why: str) -> None:
    if not ok:
        raise ParameterError(f"{type(obj).__name__}.{name}: {why}, got {getattr(obj, name)!r}")
