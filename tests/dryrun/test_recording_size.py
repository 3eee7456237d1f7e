"""What a `teleop run` on the simulated rig stores (format 3): the encoder and gauge columns as the rig's
counts, `display_x` once, the reader's arrays bit for bit what the loop produced, and the size the
README and docs/recording_format.md state for a 5-minute walking trial (16.4–18.5 MB measured)."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from app.recording.reader import read_session, read_signals
from tools.trial_sizes import trial_sizes


def _day2(sessions) -> Path:
    rc, stdout, stderr, _ = sessions["day2_position_control"]
    assert rc == 0, stderr[-2000:]
    return Path(stdout.strip().splitlines()[-1])


def test_a_5_minute_walking_trial_takes_14_to_20_mb(sessions):
    sizes = [(name, size) for name, posture, duration_s, size in trial_sizes(str(_day2(sessions)))
             if posture == "walking" and duration_s == 300.0]
    assert len(sizes) == 4
    for name, size in sizes:
        assert 14e6 <= size <= 20e6, (name, size / 1e6)


def test_sensor_columns_are_counts_that_unpack_to_the_grid_and_display_x_is_a_link(sessions):
    path = _day2(sessions)
    info = read_session(path)
    walking = next(t for t in info.trials if t.posture == "walking")
    sig = read_signals(path, walking, ["wrist_angle_deg", "digit_torque_nm", "display_x", "gait_phase_pct"])
    with h5py.File(path, "r") as f:
        g = f[walking.group]
        assert g["display_x"] == g["gait_phase_pct"]
        for name in ("wrist_angle_deg", "digit_angle_deg", "motor_angle_deg", "digit_torque_nm"):
            assert g[name].dtype == np.int32, name
            assert g[name + ".exact"].id.get_num_chunks() == 0, name  # the simulated rig is on its grid
        counts = g["wrist_angle_deg"][: walking.n_rows]
    # the reader's degrees are the rig's 0.18° counts, computed here independently
    np.testing.assert_array_equal(sig.signals["wrist_angle_deg"], 0.18 * counts.astype(float))
    np.testing.assert_array_equal(sig.signals["digit_torque_nm"] * 20.0, np.rint(sig.signals["digit_torque_nm"] * 20.0))
    np.testing.assert_array_equal(sig.signals["display_x"], sig.signals["gait_phase_pct"])
