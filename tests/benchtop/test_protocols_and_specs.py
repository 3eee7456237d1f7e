"""Benchtop protocols: the sweep and steps trajectories load into specs that behave as the paper's
tests (3 s per frequency, phase-continuous sines, masses in triplicate in both directions), and
mistakes get located messages that say the test's units."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from app.protocol.loader import check_protocol, load_plan
from app.protocol.spec import BENCHTOP_LEAD_S, StepsTrajectory, SweepTrajectory

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = {p.stem: p for p in (ROOT / "protocols").glob("benchtop_*.yaml")}


def _messages(tmp_path: Path, body: str) -> list[str]:
    path = tmp_path / "bench.yaml"
    path.write_text("name: bench\ndescription: benchtop checks\n" + textwrap.dedent(body))
    return [m.split(":", 2)[1] + ":" + m.split(":", 2)[2] for m in check_protocol(path)]


def _block(mode: str, trajectory: str, extra: str = "") -> str:
    return f"""
    blocks:
      - name: b
        kind: benchtop
        posture: benchtop
        mode: {mode}{extra}
        trials:
          - name: t
            trajectory: {trajectory}
    """


def test_the_shipped_benchtop_protocols_are_the_papers_tests():
    # the paper's five Sec. IV tests, plus the loaded-cable test that identifies k_c (an addition)
    assert set(SHIPPED) == {"benchtop_ankle_torque", "benchtop_ankle_position", "benchtop_wrist_torque",
                            "benchtop_wrist_static", "benchtop_ankle_torque_accuracy", "benchtop_cable_loading"}
    torque = load_plan(SHIPPED["benchtop_ankle_torque"]).trials[0]
    position = load_plan(SHIPPED["benchtop_ankle_position"]).trials[0]
    wrist = load_plan(SHIPPED["benchtop_wrist_torque"]).trials[0]
    assert torque.trajectory.frequencies_hz == tuple(float(f) for f in range(1, 11))
    assert position.trajectory.frequencies_hz == pytest.approx([0.25 * k for k in range(1, 41)])
    assert wrist.trajectory.frequencies_hz == position.trajectory.frequencies_hz
    for spec in (torque, position, wrist):
        assert spec.trajectory.seconds_each == 3.0 and spec.ilc_on_at_s is None and not spec.haptics
        assert spec.duration_s == pytest.approx(2 * BENCHTOP_LEAD_S + 3.0 * len(spec.trajectory.frequencies_hz))
    assert (torque.trajectory.units, position.trajectory.units, wrist.trajectory.units) == ("N·m", "deg", "N·m")
    static = load_plan(SHIPPED["benchtop_wrist_static"]).trials[0].trajectory
    assert len(static.values) == 5 and static.repeats == 3 and static.directions == ("extension", "flexion")
    assert static.units == "kg"
    known = load_plan(SHIPPED["benchtop_ankle_torque_accuracy"]).trials[0].trajectory
    assert max(known.values) == 15.0 and known.units == "N·m"


def test_sweep_reference_holds_each_frequency_for_its_segment_without_jumps():
    sw = SweepTrajectory((0.25, 1.0, 6.0), amplitude=2.0, seconds_each=3.0, offset=1.0)
    t = np.arange(0.0, sw.duration_s, 0.001)
    r = np.array([sw.reference_at(x) for x in t])
    assert r[t < BENCHTOP_LEAD_S] == pytest.approx(1.0)
    assert r[t >= BENCHTOP_LEAD_S + 9.0 + 0.5 * BENCHTOP_LEAD_S] == pytest.approx(1.0)  # faded out to the offset
    assert np.max(np.abs(np.diff(r))) < 2.0 * 2 * math.pi * 6.0 * 0.001 * 1.01  # no step larger than the 6 Hz slope
    for start, end, f in sw.segments():
        seg = (t >= start) & (t < end)
        a, b = np.sin(2 * np.pi * f * t[seg]), np.cos(2 * np.pi * f * t[seg])
        coef, *_ = np.linalg.lstsq(np.column_stack([a, b, np.ones_like(a)]), r[seg], rcond=None)
        assert math.hypot(coef[0], coef[1]) == pytest.approx(2.0, rel=1e-6) and coef[2] == pytest.approx(1.0)


def test_steps_run_every_value_in_each_repeat_then_the_other_direction():
    st = StepsTrajectory((0.2, 0.4), seconds_each=5.0, repeats=3, directions=("extension", "flexion"), units="kg")
    order = [(v, d, r) for _, _, v, d, r in st.segments()]
    assert order[:3] == [(0.2, "extension", 0), (0.4, "extension", 0), (0.2, "extension", 1)]
    assert order[6:8] == [(0.2, "flexion", 0), (0.4, "flexion", 0)] and len(order) == 12
    assert st.reference_at(BENCHTOP_LEAD_S + 1.0) == 0.2 and st.reference_at(BENCHTOP_LEAD_S + 31.0) == -0.2
    assert st.reference_at(0.5) == 0.0 and st.average_s == 2.5


def test_the_static_wrist_test_defaults_to_both_directions(tmp_path: Path):
    path = tmp_path / "b.yaml"
    path.write_text("name: b\ndescription: d\n" + textwrap.dedent(_block(
        "wrist_static_torque", "{steps: {values: [0.2, 0.4], seconds_each: 4}}")))
    (spec,) = load_plan(path).trials
    assert spec.trajectory.directions == ("extension", "flexion")
    assert spec.duration_s == pytest.approx(2 * BENCHTOP_LEAD_S + 2 * 3 * 2 * 4.0)


@pytest.mark.parametrize("mode, trajectory, extra, expected", [
    ("ankle_torque_response", "{sweep: {frequencies_hz: [1, 2], amplitude: 5, offset: 2}}", "",
     "11: blocks[0].trials[0].trajectory: the digit torque would reach -3 N·m (offset − amplitude), but a Bowden "
     "cable can only pull: make offset at least amplitude"),
    ("ankle_position_response", "{sweep: {frequencies_hz: [1, 2], amplitude: 25}}", "",
     "11: blocks[0].trials[0].trajectory: the sweep reaches 25 deg (|offset| + amplitude), beyond the ankle "
     "range of ±19°"),
    ("wrist_torque_response", "{sweep: {frequencies_hz: [1, 20], amplitude: 0.5}}", "",
     "11: blocks[0].trials[0].trajectory: amplitude 0.5 N·m at 20 Hz changes by 63 N·m/s, above the wrist "
     "torque rate limit of 40 N·m/s; lower the amplitude or the highest frequency"),
    ("wrist_static_torque", "{sweep: {frequencies_hz: [1], amplitude: 1}}", "",
     "11: blocks[0].trials[0].trajectory: blocks[0].mode is 'wrist_static_torque', which takes a steps "
     "trajectory in kg, e.g. {steps: {values: [...], seconds_each: ..., repeats: 3}}"),
    ("ankle_torque_accuracy", "{steps: {values: [1, 2], seconds_each: 3, directions: [flexion]}}", "",
     "11: blocks[0].trials[0].trajectory: directions apply to wrist_static_torque only; the ankle digits are "
     "loaded one way (leave directions out)"),
    ("ankle_position_response", "{sweep: {frequencies_hz: {start: 1, stop: 10.5, step: 1}, amplitude: 2}}", "",
     "11: blocks[0].trials[0].trajectory.sweep.frequencies_hz.stop: 10.5 Hz is not reached from 1 Hz in steps "
     "of 1 Hz; make stop − start a multiple of step"),
    ("ankle_position_response", "{sweep: {frequencies_hz: [1, 2], amplitude: 2}}", "\n        haptics: true",
     "9: blocks[0].haptics: benchtop tests run without haptics (paper Sec. IV), but blocks[0].mode is "
     "'ankle_position_response'; set haptics: false"),
    ("position", "{sweep: {frequencies_hz: [1, 2], amplitude: 2}}", "",
     "11: blocks[0].trials[0].trajectory: a sweep is the trajectory of a benchtop test (ankle_torque_response, "
     "ankle_position_response, wrist_torque_response), but blocks[0].mode is 'position'; give a CSV or an "
     "inline sine, or a benchtop mode"),
])
def test_benchtop_mistakes_get_located_messages(tmp_path, mode, trajectory, extra, expected):
    assert _messages(tmp_path, _block(mode, trajectory, extra)) == [expected]


def test_a_benchtop_test_outside_a_benchtop_block_and_a_too_short_duration_are_reported(tmp_path):
    messages = _messages(tmp_path, """
    blocks:
      - name: b
        kind: testing
        posture: walking
        mode: ankle_torque_response
        trials:
          - name: t
            duration_s: 10
            trajectory: {sweep: {frequencies_hz: [1, 2, 3], amplitude: 2, offset: 5}}
    """)
    assert ("6: blocks[0].kind: is 'testing' but blocks[0].mode is 'ankle_torque_response', a benchtop test "
            "(paper Sec. IV); run it with kind: benchtop and posture: benchtop") in messages
    assert ("11: blocks[0].trials[0].duration_s: is 10 s but the benchtop test at blocks[0].trials[0].trajectory "
            "takes 11 s; leave duration_s out (it is taken from the test) or make it at least that long") in messages
