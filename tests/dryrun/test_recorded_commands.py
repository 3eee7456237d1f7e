""""No command ever leaves its limits", checked on what the dry runs recorded: every row of every trial
of every shipped protocol (`tests/recorded_limits.py`; limits from the protocol compiled anew, not from
the safety layer). The helper itself is shown to fail on a recording that breaks each limit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from app.core.params import DeviceParams, Fit, Gains
from app.protocol.loader import load_plan
from tests.core.limits import Limits
from tests.recorded_limits import check_commands, check_session_file

ROOT = Path(__file__).resolve().parents[2]
PROTOCOLS = sorted((ROOT / "protocols").glob("*.yaml"))


@pytest.mark.parametrize("protocol", [p.stem for p in PROTOCOLS])
def test_every_recorded_command_of_a_dry_run_is_within_the_limits(sessions, protocol):
    rc, stdout, stderr, _ = sessions[protocol]
    assert rc == 0, stderr[-2000:]
    path = Path(stdout.strip().splitlines()[-1])
    plan = load_plan(ROOT / "protocols" / f"{protocol}.yaml")
    rows = check_session_file(path, plan)
    assert rows == round(sum(s.duration_s for s in plan.trials) * 1000)  # every planned row was checked


def _clean(n: int = 2000):
    t = np.arange(n) * 0.001
    wrist = 0.3 * np.sin(2 * np.pi * 0.5 * t)
    drum = np.stack([10 * np.sin(2 * np.pi * 0.5 * t + k) for k in range(3)], axis=1)
    return wrist, drum, np.zeros(n, bool)


LIM = Limits(DeviceParams(), Gains(), Fit())


def test_the_check_passes_a_clean_recording_and_allows_the_drop_to_zero_in_the_safe_state():
    wrist, drum, safe = _clean()
    wrist[1500:] = 0.0
    safe[1500:] = True
    drum[1500:] = drum[1499]
    assert check_commands(wrist, drum, safe, LIM) == 2000


@pytest.mark.parametrize("breakage, message", [
    ("wrist_over", "beyond"), ("wrist_jump", "in one tick"), ("torque_in_safe", "in a safe row"),
    ("drum_out", "outside"), ("drum_jump", "moved"), ("nan", "non-finite")])
def test_the_check_fails_a_recording_that_breaks_a_limit(breakage, message):
    wrist, drum, safe = _clean()
    if breakage == "wrist_over":
        wrist[700] = LIM.wrist_nm * 1.001
        wrist[699] = wrist[701] = LIM.wrist_nm * 0.99  # a rate the limit allows
    elif breakage == "wrist_jump":
        wrist[900:] += 2.0 * LIM.wrist_step_nm
        wrist = np.clip(wrist, -0.9, 0.9)
    elif breakage == "torque_in_safe":
        safe[1200:] = True
        drum[1200:] = drum[1199]
    elif breakage == "drum_out":
        drum[:, 1] += LIM.drum_hi[1] - 10.0 + 0.01  # the peak just above the range, smoothly
    elif breakage == "drum_jump":
        drum[1000:, 2] += 1.01 * LIM.drum_step_deg
    else:
        drum[300, 0] = np.nan
    with pytest.raises(AssertionError, match=message):
        check_commands(wrist, drum, safe, LIM)
