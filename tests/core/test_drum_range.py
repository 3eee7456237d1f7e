"""Issue 12, item 7: no drum command outside its range, from the first tick — also when the first drum
reading lies inside the watchdog's band (a reading a little beyond the range is not a fault) but
outside the command range, and in the safe hold."""

import pytest

from app.core.controller import Controller
from app.core.kinematics import ankle_to_digits
from app.core.params import DeviceParams, Fit, Gains
from app.core.samples import SensorSample
from tests.core.limits import Limits

DEV, FIT, GAINS = DeviceParams(), Fit(), Gains()
LIM = Limits(DEV, GAINS, FIT)
D0 = ankle_to_digits(0.0, FIT, DEV)


def sample(k, drum_deg):
    return SensorSample(k / 1000.0, k, 0.0, D0, (0.0, 0.0, 0.0), drum_deg)


@pytest.mark.parametrize("mode", ["position", "torque", "ankle_torque_response", "ankle_position_response"])
@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_first_drum_reading_beyond_the_range_never_gives_a_command_beyond_it(mode, side):
    off = 20.0  # inside the watchdog's 30° band beyond the command range
    first = tuple((LIM.drum_hi[i] + off) if side > 0 else (LIM.drum_lo[i] - off) for i in range(3))
    ctrl = Controller(DEV, GAINS, FIT, mode=mode)
    ctrl.set_reference(0.0)
    ctrl.start(0.0)
    prev = None
    for k in range(50):
        out = ctrl.step(k / 1000.0, sample(k, first))
        assert not out.safe, "a reading inside the watchdog band is not a fault"
        drum = out.command.motor_angle_cmd_deg
        assert LIM.drum_in_range(drum), f"tick {k}: drum command {drum} outside {LIM.drum_lo}…{LIM.drum_hi}"
        if prev is not None:
            assert all(abs(drum[i] - prev[i]) <= LIM.drum_step_deg + 1e-9 for i in range(3))
        prev = drum


@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_safe_hold_from_the_first_tick_stays_in_range(side):
    first = tuple((LIM.drum_hi[i] + 25.0) if side > 0 else (LIM.drum_lo[i] - 25.0) for i in range(3))
    ctrl = Controller(DEV, GAINS, FIT)
    ctrl.start(0.0)
    ctrl.estop(0.0)
    for k in range(100):
        out = ctrl.step(k / 1000.0, sample(k, first))
        assert out.safe and out.command.wrist_torque_cmd_nm == 0.0
        assert LIM.drum_in_range(out.command.motor_angle_cmd_deg), f"tick {k}: {out.command.motor_angle_cmd_deg}"


def test_idle_hold_before_start_stays_in_range():
    first = tuple(LIM.drum_hi[i] + 25.0 for i in range(3))
    ctrl = Controller(DEV, GAINS, FIT)
    for k in range(10):
        assert LIM.drum_in_range(ctrl.step(k / 1000.0, sample(k, first)).command.motor_angle_cmd_deg)


def test_limits_match_the_safety_layer():
    sl = Controller(DEV, GAINS, FIT).safety
    assert sl.motor_min_deg == pytest.approx(LIM.drum_lo) and sl.motor_max_deg == pytest.approx(LIM.drum_hi)
