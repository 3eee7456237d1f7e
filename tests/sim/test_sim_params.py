"""Simulator parameters: validation errors that say what to fix; the embedded normative data."""

from __future__ import annotations

import csv
from dataclasses import fields
from pathlib import Path

import pytest

from app.core.params import ParameterError
from app.devices.sim.backend import SimBackend
from app.devices.sim.normative import ANKLE_ANGLE_DEG, ANKLE_MOMENT_NM_PER_KG
from app.devices.sim.params import (
    GaitSimParams,
    PostureSimParams,
    ProsthesisSimParams,
    SensorSimParams,
    SimParams,
    WristSimParams,
)

NORMATIVE_CSV = (Path(__file__).resolve().parents[2] / "trajectories" / "source"
                 / "fukuchi2018_treadmill_0p8-1p0ms_right_ankle.csv")
"""The tracked copy of the normative data set the simulator's curves were taken from."""


@pytest.mark.parametrize("cls, name, value, words", [
    (ProsthesisSimParams, "servo_natural_frequency_hz", 500.0, "1–150 Hz"),
    (ProsthesisSimParams, "cable_stiffness_n_per_m", -1.0, "negative"),
    (GaitSimParams, "stance_fraction_min", 0.7, "stance_fraction_mean"),
    (GaitSimParams, "body_mass_kg", float("nan"), "finite"),
    (PostureSimParams, "standing_weight_share", 1.5, "0–1"),
    (WristSimParams, "human_stiffness_nm_per_rad", 0.0, "positive"),
    (SensorSimParams, "digit_encoder_resolution_deg", 0.0, "positive"),
])
def test_bad_values_name_the_field_and_the_fix(cls, name, value, words) -> None:
    with pytest.raises(ParameterError) as e:
        cls(**{name: value})
    assert f"{cls.__name__}.{name}" in str(e.value)
    assert words in str(e.value)


def test_every_parameter_says_where_its_value_comes_from() -> None:
    import ast
    import inspect

    import app.devices.sim.params as mod
    tree = ast.parse(inspect.getsource(mod))
    for node in ast.walk(tree):
        if isinstance(node, ast.ClassDef) and node.name.endswith("Params") and node.name != "SimParams":
            body = node.body
            for i, stmt in enumerate(body):
                if isinstance(stmt, ast.AnnAssign):
                    doc = body[i + 1] if i + 1 < len(body) else None
                    assert isinstance(doc, ast.Expr) and isinstance(doc.value, ast.Constant), \
                        f"{node.name}.{stmt.target.id} has no docstring"  # type: ignore[union-attr]
    assert {f.name for f in fields(SimParams)} == {"prosthesis", "gait", "postures", "wrist", "sensors"}


def test_set_condition_rejects_unknown_postures_and_modes() -> None:
    sim = SimBackend()
    with pytest.raises(ParameterError, match="posture must be one of"):
        sim.set_condition("running", "position")
    with pytest.raises(ParameterError, match="mode must be one of"):
        sim.set_condition("walking", "impedance")
    with pytest.raises(RuntimeError, match="open"):
        sim.read()


def test_embedded_normative_curves_match_the_tracked_csv() -> None:
    with NORMATIVE_CSV.open() as f:  # in the repository: never skipped
        rows = list(csv.DictReader(f))
    assert len(rows) == len(ANKLE_ANGLE_DEG) == len(ANKLE_MOMENT_NM_PER_KG) == 101
    for r, a, m in zip(rows, ANKLE_ANGLE_DEG, ANKLE_MOMENT_NM_PER_KG, strict=True):
        assert float(r["ankle_angle_deg_mean"]) == pytest.approx(a, abs=1e-4)
        assert float(r["ankle_moment_Nm_per_kg_mean"]) == pytest.approx(m, abs=1e-4)
