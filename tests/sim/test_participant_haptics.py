"""The haptic torque as the participant feels it (position control, Eq. 2): it extends a naive
participant's wrist at push-off, which dorsiflexes the ankle and unloads the toes; a participant who
has learned to anticipate it is deflected less."""

from __future__ import annotations

import numpy as np
from participant_runs import haptics_off_on


def _peaks(res, key):  # noqa: ANN001, ANN202
    return res[False][key].mean(0).max(), res[True][key].mean(0).max()


def test_haptics_extend_the_naive_wrist_and_lower_the_push_off_torque() -> None:
    """Bands around docs/simulation.md's figures (seed 21, w = 0.6: wrist peak +1.8°, ankle peak
    +0.9°, peak ankle torque −7 N·m). Expected from the physics, not the code: 0.7 N·m of push-off
    wrist torque on K_h = 15 N·m/rad deflects ~2.7° before visual correction; α = 0.5 halves it at the
    ankle; ~3 N·m/° of ground stiffness per toe turns that into several N·m."""
    res = haptics_off_on(seed=21, skill=0.6, duration_s=40.0)
    w_off, w_on = _peaks(res, "wrist_angle_deg")
    a_off, a_on = _peaks(res, "ankle_angle_deg")
    t_off, t_on = _peaks(res, "ankle_torque_nm")
    assert 0.5 <= w_on - w_off <= 3.5
    assert 0.25 <= a_on - a_off <= 1.75
    assert 2.0 <= t_off - t_on <= 15.0
    diff = np.sqrt(np.mean((res[True]["ankle_torque_nm"].mean(0) - res[False]["ankle_torque_nm"].mean(0)) ** 2))
    assert 1.5 <= diff <= 8.0


def test_a_participant_who_anticipates_the_torque_is_deflected_less() -> None:
    naive = haptics_off_on(seed=21, skill=0.6, duration_s=40.0)
    trained = haptics_off_on(seed=21, skill=1.0, duration_s=40.0)  # counters haptic_use_max_fraction = 0.5
    def deflection(res):  # noqa: ANN001, ANN202
        off, on = _peaks(res, "wrist_angle_deg")
        return on - off
    assert deflection(trained) < 0.75 * deflection(naive)
