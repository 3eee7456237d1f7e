"""The checks every simulated-rig parameter group runs in `__post_init__` (finite, non-negative, bounded)."""

from __future__ import annotations

import math
from dataclasses import fields

from app.core.params import ParameterError


def _check(obj: object) -> None:
    """Every numeric field finite and non-negative (all of these are magnitudes)."""
    for f in fields(obj):  # type: ignore[arg-type]
        v = getattr(obj, f.name)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        if not math.isfinite(v):
            raise ParameterError(f"{type(obj).__name__}.{f.name}: must be a finite number, got {v!r}")
        if v < 0:
            raise ParameterError(f"{type(obj).__name__}.{f.name}: must not be negative, got {v!r}")


def _require(obj: object, name: str, ok: bool, why: str) -> None:
    if not ok:
        raise ParameterError(f"{type(obj).__name__}.{name}: {why}, got {getattr(obj, name)!r}")
