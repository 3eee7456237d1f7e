"""The shipped protocols load, and compile to the paper's Fig. 6 sessions (Sec. V-A)."""

from __future__ import annotations

from pathlib import Path

import pytest

from app.protocol.loader import describe_plan, load_plan
from app.protocol.spec import SineTrajectory, TableTrajectory

PROTOCOLS = Path(__file__).resolve().parents[2] / "protocols"
SHIPPED = sorted(PROTOCOLS.glob("*.yaml"))


def test_the_three_protocols_are_shipped() -> None:
    assert {p.name for p in SHIPPED} >= {"day1_torque_control.yaml", "day2_position_control.yaml", "demo.yaml"}


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_protocol_loads(path: Path) -> None:
    plan = load_plan(path)
    assert plan.trials
    assert plan.description.strip()
    assert plan.yaml_text == path.read_text(encoding="utf-8")
    for spec in plan.trials:
        if isinstance(spec.trajectory, SineTrajectory):
            assert spec.x_axis == "time"
        else:
            assert spec.x_axis == spec.trajectory.x_axis


def test_day2_is_position_control_without_then_with_haptics() -> None:
    plan = load_plan(PROTOCOLS / "day2_position_control.yaml")
    blocks = list(dict.fromkeys(spec.block for spec in plan.trials))
    assert blocks == ["pos_training_seated", "pos_training_standing", "pos_testing_walking",
                      "posh_training_seated", "posh_training_standing", "posh_testing_walking"]
    assert len(plan.trials) == 12  # two trials per block
    assert all(spec.mode == "position" and spec.duration_s == 300.0 for spec in plan.trials)
    assert [spec.haptics for spec in plan.trials] == [False] * 6 + [True] * 6
    walking = [spec for spec in plan.trials if spec.posture == "walking"]
    assert len(walking) == 4
    for spec in walking:
        assert spec.ilc_on_at_s == 210.0
        assert spec.x_axis == "gait"
        assert isinstance(spec.trajectory, TableTrajectory)
    assert [spec.trajectory.name for spec in walking] == ["passive_walking.csv", "active_push_off.csv"] * 2
    testing = [spec.key for spec in plan.trials if spec.kind == "testing"]
    assert testing == ["pos_testing_walking/passive_walking", "pos_testing_walking/active_push_off",
                       "posh_testing_walking/passive_walking", "posh_testing_walking/active_push_off"]
    for spec in plan.trials:
        if spec.posture != "walking":
            assert spec.ilc_on_at_s is None
            assert isinstance(spec.trajectory, SineTrajectory)


def test_day1_is_acclimation_then_torque_control_with_the_virtual_spring() -> None:
    plan = load_plan(PROTOCOLS / "day1_torque_control.yaml")
    assert plan.trials[0].block == "acclimation"
    assert all(spec.duration_s < 300.0 for spec in plan.trials if spec.block == "acclimation")
    torque = [spec for spec in plan.trials if spec.block != "acclimation"]
    assert {spec.posture for spec in torque} == {"seated", "standing", "walking"}
    assert all(spec.mode == "torque" and spec.haptics and spec.ilc_on_at_s is None for spec in torque)
    assert all(spec.duration_s == 300.0 for spec in torque)
    testing = [spec for spec in plan.trials if spec.kind == "testing"]
    assert [(spec.trial, spec.x_axis, spec.trajectory.label) for spec in testing] == [
        ("less_plantarflexion", "stance", "less_plantarflexion.csv"),
        ("more_plantarflexion", "stance", "more_plantarflexion.csv")]
    sines = {(s.trajectory.amplitude_deg, s.trajectory.frequency_hz) for s in torque
             if isinstance(s.trajectory, SineTrajectory)}
    assert len(sines) == 4  # various amplitudes and frequencies


def test_demo_takes_two_minutes_and_shows_each_kind_of_trial() -> None:
    plan = load_plan(PROTOCOLS / "demo.yaml")
    assert sum(spec.duration_s for spec in plan.trials) == 120.0
    seated, walking, torque = plan.trials
    assert (seated.posture, seated.x_axis, seated.duration_s) == ("seated", "time", 30.0)
    assert (walking.mode, walking.haptics, walking.duration_s, walking.ilc_on_at_s) == ("position", True, 60.0, 40.0)
    assert (torque.mode, torque.x_axis, torque.duration_s) == ("torque", "stance", 30.0)


def test_describe_plan_lists_blocks_trials_and_total_time() -> None:
    text = describe_plan(load_plan(PROTOCOLS / "day2_position_control.yaml"))
    assert "6 blocks, 12 trials, 60 min in total" in text
    assert "block posh_testing_walking: testing, walking" in text
    assert "passive_walking.csv, ILC from 210 s" in text
    assert describe_plan(load_plan(PROTOCOLS / "demo.yaml")).endswith("3 blocks, 3 trials, 2 min in total")
