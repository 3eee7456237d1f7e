"""Safety: with seeded random and adversarial sensor streams no command leaves its limits, and the
safe state (wrist torque 0, drums held) is reached in the tick the bad sample arrives."""

import math
import random

import pytest

from app.core.controller import Controller
from app.core.kinematics import ankle_to_digits
from app.core.params import DeviceParams, Fit, Gains
from app.core.samples import SensorSample
from tests.core.limits import Limits

DEV, FIT = DeviceParams(), Fit()
D0 = ankle_to_digits(0.0, FIT, DEV)
FAULTS = ("nan", "inf", "spike_torque", "spike_wrist", "digit_range", "frozen")


def plausible(rng, k, wrist_deg=None):
    w = rng.uniform(-60, 60) if wrist_deg is None else wrist_deg
    da = tuple(d + rng.uniform(-15, 15) for d in D0)
    dq = (rng.uniform(0, 40), rng.uniform(0, 80), rng.uniform(0, 80))
    ma = tuple(rng.uniform(-40, 40) for _ in range(3))
    return SensorSample(k / 1000.0, k, w, da, dq, ma)


def corrupt(rng, s, kind):
    if kind == "nan":
        return SensorSample(s.t_s, s.counter, math.nan, s.digit_angle_deg, s.digit_torque_nm, s.motor_angle_deg)
    if kind == "inf":
        return SensorSample(s.t_s, s.counter, s.wrist_angle_deg, s.digit_angle_deg,
                            (s.digit_torque_nm[0], math.inf, 0.0), s.motor_angle_deg)
    if kind == "spike_torque":
        return SensorSample(s.t_s, s.counter, s.wrist_angle_deg, s.digit_angle_deg,
                            (1e4, s.digit_torque_nm[1], s.digit_torque_nm[2]), s.motor_angle_deg)
    if kind == "spike_wrist":
        return SensorSample(s.t_s, s.counter, rng.choice((-1, 1)) * 400.0, s.digit_angle_deg,
                            s.digit_torque_nm, s.motor_angle_deg)
    if kind == "digit_range":
        return SensorSample(s.t_s, s.counter, s.wrist_angle_deg, (-90.0, 200.0, 0.0), s.digit_torque_nm,
                            s.motor_angle_deg)
    raise AssertionError(kind)


def check_limits(cmd, prev, ctrl, gains):
    lim = gains.wrist_torque_limit_nm
    assert -lim - 1e-12 <= cmd.command.wrist_torque_cmd_nm <= lim + 1e-12
    step = DEV.motor_velocity_max_deg_s * DEV.dt_s
    drum = Limits(DEV, gains, FIT)  # the range from the parameters, not from the safety layer under test
    for i in range(3):
        m = cmd.command.motor_angle_cmd_deg[i]
        assert math.isfinite(m)
        assert drum.drum_lo[i] - 1e-9 <= m <= drum.drum_hi[i] + 1e-9  # from the first tick: no exemption
        if prev is not None:
            assert abs(m - prev.command.motor_angle_cmd_deg[i]) <= step + 1e-9
    if prev is not None and not cmd.safe:  # the safe state drops the torque to 0 at once, by design
        assert abs(cmd.command.wrist_torque_cmd_nm - prev.command.wrist_torque_cmd_nm) <= gains.wrist_torque_rate_max_nm_s * DEV.dt_s + 1e-9


@pytest.mark.parametrize("mode", ["position", "torque"])
@pytest.mark.parametrize("seed", range(6))
def test_random_and_adversarial_streams_never_exceed_limits(mode, seed):
    rng = random.Random(seed)
    gains = Gains(wrist_torque_limit_nm=rng.choice((1.0, 0.6, 0.3)), k_t=0.02)
    ctrl = Controller(DEV, gains, FIT, mode=mode)
    ctrl.set_haptics(True)
    ctrl.set_ilc(mode == "position")
    ctrl.start(0.0)
    fault_at = rng.randrange(600, 3000)
    kind = FAULTS[seed % len(FAULTS)]
    prev = None
    frozen = None
    for k in range(fault_at + 200):
        s = plausible(rng, k)
        if k >= fault_at:
            if kind == "frozen":
                frozen = frozen or s
                s = frozen
            else:
                s = corrupt(rng, s, kind)
        cmd = ctrl.step(k / 1000.0, s)
        check_limits(cmd, prev, ctrl, gains)
        if kind != "frozen" and k == fault_at:
            assert cmd.safe and cmd.command.wrist_torque_cmd_nm == 0.0
            assert cmd.command.motor_angle_cmd_deg == prev.command.motor_angle_cmd_deg  # drums held where they were
        if kind == "frozen" and k == fault_at + gains.stale_ticks:
            assert cmd.safe and cmd.command.wrist_torque_cmd_nm == 0.0
        prev = cmd
    kinds = [e.kind for e in ctrl.drain_events()]
    assert "safe_state" in kinds
    expected = {"nan": "watchdog_nan", "inf": "watchdog_nan", "frozen": "watchdog_stale"}.get(kind, "watchdog_range")
    assert expected in kinds
    assert ctrl.state == "safe"


def test_estop_reaches_safe_state_within_one_tick():
    rng = random.Random(9)
    ctrl = Controller(DEV, Gains(k_t=0.01), FIT)
    ctrl.set_haptics(True)
    ctrl.start(0.0)
    for k in range(1500):
        prev = ctrl.step(k / 1000.0, plausible(rng, k, wrist_deg=10.0))
    assert abs(prev.command.wrist_torque_cmd_nm) > 0.1
    ctrl.estop(1.5)
    cmd = ctrl.step(1.5, plausible(rng, 1500, wrist_deg=10.0))
    assert cmd.safe and cmd.command.wrist_torque_cmd_nm == 0.0
    assert cmd.command.motor_angle_cmd_deg == prev.command.motor_angle_cmd_deg
    assert [e.kind for e in ctrl.drain_events()][-1] == "estop"


def test_overrun_trips_watchdog_in_the_same_tick():
    rng = random.Random(2)
    ctrl = Controller(DEV, Gains(), FIT)
    ctrl.start(0.0)
    for k in range(100):
        ctrl.step(k / 1000.0, plausible(rng, k, 0.0))
    ctrl.report_lateness(0.012)
    assert ctrl.step(0.1, plausible(rng, 100, 0.0)).safe
    assert "watchdog_overrun" in [e.kind for e in ctrl.drain_events()]


def test_wrist_saturation_is_one_event_not_one_per_tick():
    rng = random.Random(4)
    ctrl = Controller(DEV, Gains(k_t=0.02, wrist_torque_limit_nm=0.5), FIT)
    ctrl.set_haptics(True)
    ctrl.start(0.0)
    for k in range(2000):
        s = plausible(rng, k, 0.0)
        s = SensorSample(s.t_s, s.counter, 0.0, s.digit_angle_deg, (0.0, 60.0, 60.0), s.motor_angle_deg)
        cmd = ctrl.step(k / 1000.0, s)
    assert cmd.command.wrist_torque_cmd_nm == pytest.approx(0.5)  # 0.02 × 120 N·m = 2.4 N·m held at 0.5
    sats = [e for e in ctrl.drain_events() if e.kind == "saturation" and "wrist" in e.detail]
    assert len(sats) == 1


def test_ramp_in_and_out_are_soft():
    ctrl = Controller(DEV, Gains(k_t=0.005, ramp_s=0.5), FIT)
    ctrl.set_haptics(True)
    ctrl.start(0.0)
    s0 = SensorSample(0.0, 0, 0.0, D0, (0.0, 50.0, 50.0), (0.0, 0.0, 0.0))
    out = []
    for k in range(2000):
        s = SensorSample(k / 1000.0, k, 0.0, D0, (0.0, 50.0, 50.0), s0.motor_angle_deg)
        if k == 1000:
            ctrl.stop(1.0)
        out.append(ctrl.step(k / 1000.0, s))
    full = 0.005 * 100.0 * (1.0)  # 0.5 N·m once the 40 Hz gauge filter settled
    assert out[250].command.wrist_torque_cmd_nm == pytest.approx(0.5 * full, rel=0.02)  # half way up the ramp
    assert out[900].command.wrist_torque_cmd_nm == pytest.approx(full, rel=0.01)
    assert out[1250].command.wrist_torque_cmd_nm == pytest.approx(0.5 * full, rel=0.02)
    assert out[1600].command.wrist_torque_cmd_nm == 0.0 and ctrl.state == "stopped"


@pytest.mark.parametrize(("k_start", "k_stop"), [(0, 525), (0, 1000), (0, 654), (950, 1550)])
def test_a_ramp_out_lasts_exactly_ramp_s_whichever_tick_it_starts_on(k_start, k_stop):
    """The trial loop's times are k·dt, and 1.025 − 0.525 is 0.49999999999999994 in floats: a ramp out
    begun at tick 525 (as an abort can land) ended a tick late, so the trial held one row more than
    `ramp_s` gives (tests/ui/test_session_gui.py saw 1027 rows for 1026). Begun on any tick it ends
    ramp_s / dt ticks later; so does a ramp in."""
    ctrl = Controller(DEV, Gains(k_t=0.005, ramp_s=0.5), FIT)
    dt = 0.001
    stopped_at = running_at = None
    for k in range(k_start, k_stop + 700):
        t = k * dt  # as app/runtime/trial.py computes it
        if k == k_start:
            ctrl.start(t)
        if k == k_stop:
            ctrl.stop(t)
        ctrl.step(t, SensorSample(t, k, 0.0, D0, (0.0, 50.0, 50.0), (0.0, 0.0, 0.0)))
        if running_at is None and ctrl.state == "running":
            running_at = k
        if stopped_at is None and ctrl.state == "stopped":
            stopped_at = k
    assert (running_at, stopped_at) == (k_start + 500, k_stop + 500)
