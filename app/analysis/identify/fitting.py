"""Least-squares helpers shared by the estimators: a 1-D profile fit with its standard error."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.optimize import minimize_scalar


def profile_fit(sse: Callable[[float], float], lo: float, hi: float, n_obs: int, n_params: int,
                grid: int = 91) -> tuple[float, float, float]:
    """Minimise `sse(x)` over [lo, hi] (a grid, then Brent's method around the best grid point);
    returns (x̂, its standard error from the curvature of the profile, residual RMS).

    The standard error is √(2σ²/SSE''(x̂)), σ² = SSE/(n_obs − n_params): the Gauss–Newton variance of a
    parameter whose other parameters are profiled out (linear ones solved exactly at every x)."""
    xs = np.linspace(lo, hi, grid)
    vals = np.array([sse(float(x)) for x in xs])
    k = int(np.argmin(vals))
    a, b = xs[max(k - 1, 0)], xs[min(k + 1, grid - 1)]
    res = minimize_scalar(sse, bounds=(a, b), method="bounded", options={"xatol": 1e-7 * (hi - lo)})
    x = float(res.x)
    f0 = float(res.fun)
    dof = max(n_obs - n_params, 1)
    sigma2 = f0 / dof
    h = 1e-3 * (hi - lo)
    lo_x, hi_x = max(lo, x - h), min(hi, x + h)
    mid = 0.5 * (lo_x + hi_x)
    step = 0.5 * (hi_x - lo_x)
    curv = (sse(hi_x) - 2.0 * sse(mid) + sse(lo_x)) / (step * step)
    se = float(np.sqrt(2.0 * sigma2 / curv)) if curv > 0 else float("inf")
    return x, se, float(np.sqrt(f0 / max(n_obs, 1)))


def linear_fit(design: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """Ordinary least squares: (coefficients, SSE, their standard errors)."""
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ coef
    sse = float(resid @ resid)
    dof = max(len(y) - design.shape[1], 1)
    cov = np.linalg.pinv(design.T @ design) * (sse / dof)
    return coef, sse, np.sqrt(np.maximum(np.diag(cov), 0.0))
