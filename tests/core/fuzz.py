"""A seeded controller fuzz: hostile sensor streams and commands, every limit checked on every tick.

`fuzz(seed, ticks)` builds a controller in a random mode (walking or benchtop), haptics and learning
on or off, random safety gains, and feeds it a plausible stream with injected hostile samples: NaN,
±inf, stale counters, readings far out of range, drum readings just beyond the command range (inside
the watchdog's band: not a fault), huge lateness; ramp-out and E-STOP arrive inside the stream. The
expectations come from the parameters (`tests/core/limits.py`), not from the safety layer:
wrist torque within ±limit and its rate (but the drop to 0 in the safe state), drums within range and
rate from the first tick, and the safe state (wrist 0, drums held) in the same tick as a fault or an
E-STOP. Used by tests/core/test_fuzz.py (10^5 ticks) and bench/controller_fuzz.py (10^7).
"""

from __future__ import annotations

import math
import random

from app.core.controller import ALL_MODES, Controller
from app.core.kinematics import ankle_to_digits
from app.core.params import DeviceParams, Fit, Gains
from app.core.samples import SensorSample
from tests.core.limits import EPS, Limits

DEV, FIT = DeviceParams(), Fit()
D0 = ankle_to_digits(0.0, FIT, DEV)
FAR = ("nan", "inf", "-inf", "wrist_far", "digit_far", "torque_far", "drum_far")


def _far(rng: random.Random, s: SensorSample, kind: str) -> SensorSample:
    w, da, dq, ma = s.wrist_angle_deg, list(s.digit_angle_deg), list(s.digit_torque_nm), list(s.motor_angle_deg)
    i = rng.randrange(3)
    if kind in ("nan", "inf", "-inf"):
        v = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}[kind]
        j = rng.randrange(5)
        if j == 0:
            w = v
        else:
            (da, dq, ma, da)[j - 1][i] = v
    elif kind == "wrist_far":
        w = rng.choice((-1.0, 1.0)) * rng.uniform(DEV.wrist_range_deg + 100.0, 1e6)
    elif kind == "digit_far":
        da[i] = rng.choice((DEV.digit_angle_min_deg - 100.0, DEV.digit_angle_max_deg + 100.0, 1e9))
    elif kind == "torque_far":
        dq[i] = rng.choice((-1e3, 10.0 * max(DEV.digit_torque_max_nm), 1e12))
    else:
        ma[i] = rng.choice((-1.0, 1.0)) * rng.uniform(1e3, 1e9)
    return SensorSample(s.t_s, s.counter, w, tuple(da), tuple(dq), tuple(ma))


class Stats:
    def __init__(self) -> None:
        self.ticks = self.safe_ticks = self.faults = self.estops = 0


def fuzz(seed: int, ticks: int, stats: Stats | None = None) -> Stats:
    """Run one seeded stream of `ticks` ticks; AssertionError on the first broken limit."""
    rng = random.Random(seed)
    stats = stats or Stats()
    gains = Gains(wrist_torque_limit_nm=rng.choice((1.0, 0.6, 0.2)), k_t=rng.choice((0.005, 0.02)),
                  wrist_torque_rate_max_nm_s=rng.choice((40.0, 10.0)), stale_ticks=rng.choice((5, 20)),
                  ramp_s=rng.choice((0.05, 0.5)))
    lim = Limits(DEV, gains, FIT)
    mode = rng.choice(ALL_MODES)
    ctrl = Controller(DEV, gains, FIT, mode=mode)
    ctrl.set_haptics(rng.random() < 0.5)
    ctrl.set_ilc(rng.random() < 0.5)
    start_at = rng.choice((0, 0, rng.randrange(0, 300)))
    stop_at = rng.randrange(200, max(201, ticks)) if rng.random() < 0.3 else -1
    estop_at = rng.randrange(0, max(1, ticks)) if rng.random() < 0.3 else -1
    p_fault = rng.choice((0.0, 1e-4, 1e-3))
    p_band = rng.choice((0.0, 0.01))
    stale_run = 0
    counter = 0
    prev_wrist, prev_drum = 0.0, None
    safe = False
    stride_s = rng.uniform(0.9, 1.5)
    for k in range(ticks):
        t = k * DEV.dt_s
        if k == start_at and ctrl.state != "safe":
            ctrl.start(t)
        if k == stop_at:
            ctrl.stop(t, "fuzz stop")
        must_be_safe = safe
        if k == estop_at:
            ctrl.estop(t, "fuzz E-STOP")
            must_be_safe = True
            stats.estops += 1
        ph = (t / stride_s) % 1.0
        stance = ph < 0.6
        load = math.sin(math.pi * ph / 0.6) if stance else 0.0
        w = 40.0 * math.sin(2.0 * math.pi * t / 3.0) + rng.gauss(0.0, 2.0)
        da = tuple(d + rng.uniform(-10.0, 10.0) for d in D0)
        dq = (rng.uniform(0.0, 30.0) * (1.0 - load), 35.0 * load + rng.uniform(0, 5), 35.0 * load + rng.uniform(0, 5))
        if prev_drum is None or rng.random() < 0.001:
            ma = tuple(rng.uniform(lim.drum_lo[i], lim.drum_hi[i]) for i in range(3))
        else:
            ma = tuple(prev_drum[i] + rng.gauss(0.0, 0.5) for i in range(3))
        if rng.random() < p_band or (k == 0 and rng.random() < 0.5):  # just beyond the range: not a fault
            i = rng.randrange(3)
            m = list(ma)
            m[i] = lim.drum_hi[i] + rng.uniform(0.0, 25.0) if rng.random() < 0.5 else lim.drum_lo[i] - rng.uniform(0, 25)
            ma = tuple(m)
        if stale_run == 0:
            counter += 1
            if rng.random() < p_fault:
                stale_run = rng.choice((2, gains.stale_ticks + 3))
        else:
            stale_run -= 1
        s = SensorSample(t, counter, w, da, dq, ma)
        fault = False
        if rng.random() < p_fault or (k == 0 and rng.random() < 0.05):
            s = _far(rng, s, rng.choice(FAR))
            fault = True
        if rng.random() < p_fault:
            late = rng.choice((gains.overrun_limit_s * 2.0, 1e9, math.inf, math.nan))
            ctrl.report_lateness(late)
            fault = True
        elif rng.random() < 0.01:
            ctrl.report_lateness(rng.uniform(0.0, 0.5 * gains.overrun_limit_s))
        ctrl.set_reference(rng.uniform(-10.0, 60.0) if rng.random() < 0.99 else math.nan)
        out = ctrl.step(t, s)
        cmd = out.command
        wrist, drum = cmd.wrist_torque_cmd_nm, cmd.motor_angle_cmd_deg
        where = f"seed {seed}, tick {k}, mode {mode}"
        assert math.isfinite(wrist) and abs(wrist) <= lim.wrist_nm + EPS, f"{where}: wrist {wrist}"
        assert all(math.isfinite(d) for d in drum), f"{where}: drum {drum}"
        assert lim.drum_in_range(drum), f"{where}: drum {drum} outside {lim.drum_lo}…{lim.drum_hi}"
        if prev_drum is not None:
            assert all(abs(drum[i] - prev_drum[i]) <= lim.drum_step_deg + EPS for i in range(3)), \
                f"{where}: drum step {drum} after {prev_drum}"
        if fault or must_be_safe:
            assert out.safe and wrist == 0.0, f"{where}: not safe in the fault's/E-STOP's tick"
            if prev_drum is not None:
                assert drum == prev_drum, f"{where}: drums not held in the safe state"
            stats.faults += int(fault and not safe)
        if out.safe and ctrl.state == "safe":
            safe = True
            assert wrist == 0.0
        else:
            assert abs(wrist - prev_wrist) <= lim.wrist_step_nm + EPS, f"{where}: wrist step {prev_wrist}→{wrist}"
        prev_wrist, prev_drum = wrist, drum
        stats.ticks += 1
        stats.safe_ticks += int(out.safe)
    return stats
