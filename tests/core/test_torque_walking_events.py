"""Issue 12, item 8: normal torque-mode walking trips no rate limit (at most 1 safety event per minute
of a normal trial), the drum commands of the stance/swing transition stay within the drum velocity
limit with a margin, and ramp-in/ramp-out are lifecycle events, not safety events."""

import numpy as np
import pytest

from app.core.controller import Controller
from app.core.params import DeviceParams
from app.runtime.dryrun import simulate, walking_spec
from app.runtime.stream import Safety

LIFECYCLE = "lifecycle:"


def safety_events(sink):
    return [r for r in sink.records if isinstance(r, Safety) and not r.kind.startswith(LIFECYCLE)]


@pytest.mark.parametrize("traj,haptics,seed", [("more_plantarflexion.csv", True, 12),
                                               ("less_plantarflexion.csv", False, 5)])
def test_normal_torque_walking_trips_no_rate_limit(traj, haptics, seed):
    minutes = 1.0
    sink, result, _ = simulate(walking_spec(mode="torque", haptics=haptics, duration_s=60.0 * minutes,
                                            traj=traj), seed=seed)
    assert result.status == "completed"
    events = safety_events(sink)
    assert [e for e in events if e.kind == "rate_limit"] == []
    assert len(events) <= 1 * minutes, [(e.t_s, e.kind, e.detail) for e in events]
    cols = sink.columns()
    dev = DeviceParams()
    step = np.abs(np.diff(cols["motor_angle_cmd_deg"], axis=0)).max()
    assert step <= 0.8 * dev.motor_velocity_max_deg_s * dev.dt_s  # shaped below the limit, not on it


def test_ramps_are_lifecycle_events():
    sink, _, _ = simulate(walking_spec(mode="position", duration_s=3.0, ilc_last_s=None), seed=1)
    kinds = [r.kind for r in sink.records if isinstance(r, Safety)]
    assert "lifecycle:ramp_in" in kinds and "lifecycle:ramp_out" in kinds
    assert "ramp_in" not in kinds and "ramp_out" not in kinds
    ctrl = Controller()
    ctrl.start(0.0)
    ctrl.stop(0.1)
    assert [e.kind for e in ctrl.drain_events()] == ["lifecycle:ramp_in", "lifecycle:ramp_out"]
