"""Gait events from the prosthesis' strain gauges (percent gait for Eq. 1's learning, stance for Eq. 3).

Heel strike: the heel digit's torque rises above `heel_on_nm` while the detector is armed, at least
`min_stride_s` after the previous heel strike. The detector re-arms once the heel torque falls below
`heel_off_nm` (hysteresis), so noise around one threshold cannot fire twice. It starts disarmed: a heel already
loaded when the estimator starts (a trial begun in stance, or standing) is not a heel strike.
Toe-off: after heel strike, the total digit torque falls below `toe_off_nm` (once the stance has lasted
at least a fifth of the running stride time).
Percent gait = 100·(t − t_HS) / T_stride and percent stance = 100·(t − t_HS) / T_stance, with T_stride
and T_stance the running means of the last `average_strides` measured strides and stances; both hold
just below 100 % if a stride runs longer than the estimate.
"""

from __future__ import annotations

from collections import deque

from app.core.params import GaitParams


class GaitEstimator:
    def __init__(self, params: GaitParams) -> None:
        self.p = params
        self.reset()

    def reset(self) -> None:
        p = self.p
        self.armed = False
        self.last_heel_strike_s: float | None = None
        self.in_stance = False
        self.strides_s: deque[float] = deque(maxlen=p.average_strides)
        self.stances_s: deque[float] = deque(maxlen=p.average_strides)
        self.stride_s = p.stride_default_s
        self.stance_s = p.stride_default_s * p.stance_default_pct / 100.0
        self.heel_strikes = 0

    def update(self, t_s: float, heel_torque_nm: float, total_torque_nm: float) -> bool:
        """Feed one tick; returns True on the tick a heel strike is detected."""
        p = self.p
        hs = False
        if self.armed:
            if heel_torque_nm > p.heel_on_nm and (
                    self.last_heel_strike_s is None or t_s - self.last_heel_strike_s >= p.min_stride_s):
                if self.last_heel_strike_s is not None:
                    stride = t_s - self.last_heel_strike_s
                    if stride < 2.5 * self.stride_s:  # a long pause (standing still) is not a stride
                        self.strides_s.append(stride)
                        self.stride_s = sum(self.strides_s) / len(self.strides_s)
                self.last_heel_strike_s = t_s
                self.armed = False
                self.in_stance = True
                self.heel_strikes += 1
                hs = True
        elif heel_torque_nm < p.heel_off_nm:
            self.armed = True
        if self.in_stance and not hs and self.last_heel_strike_s is not None:
            elapsed = t_s - self.last_heel_strike_s
            if total_torque_nm < p.toe_off_nm and elapsed > 0.2 * self.stride_s:
                self.in_stance = False
                self.stances_s.append(elapsed)
                self.stance_s = sum(self.stances_s) / len(self.stances_s)
        return hs

    def gait_pct(self, t_s: float) -> float:
        if self.last_heel_strike_s is None:
            return 0.0
        pct = 100.0 * (t_s - self.last_heel_strike_s) / self.stride_s
        return pct if pct < 99.9 else 99.9

    def stance_pct(self, t_s: float) -> float:
        if self.last_heel_strike_s is None or not self.in_stance:
            return 100.0
        pct = 100.0 * (t_s - self.last_heel_strike_s) / self.stance_s
        return pct if pct < 100.0 else 100.0
