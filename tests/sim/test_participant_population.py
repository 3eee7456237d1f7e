"""Participants differ by seed (app/devices/sim/population.py), and `teleop run --seed N` runs the
participant seed N draws, recording the drawn parameters in the session file."""

from __future__ import annotations

import json
import math
import statistics

import pytest

from app.devices.factory import make_backend
from app.devices.sim.params import SimParams
from app.devices.sim.population import POPULATION, draw_participant

DEFAULTS = SimParams()


def _default(s) -> float:  # noqa: ANN001
    return float(getattr(DEFAULTS.wrist if s.group == "wrist" else DEFAULTS.gait, s.field))


def test_the_same_seed_draws_the_same_participant_and_another_seed_another() -> None:
    a, drawn_a = draw_participant(5)
    b, drawn_b = draw_participant(5)
    _, drawn_c = draw_participant(6)
    assert a == b and drawn_a == drawn_b
    assert all(drawn_a[s.field] != drawn_c[s.field] for s in POPULATION)
    # the drawn values are the parameters the rig gets
    assert a.wrist.visual_delay_s == drawn_a["visual_delay_s"]
    assert a.gait.stride_time_mean_s == drawn_a["stride_time_mean_s"]


def test_the_population_has_the_documented_centres_spreads_and_ranges() -> None:
    """Over 1500 participants each parameter's sample matches its declared distribution: inside its
    range, centred on the default (median for lognormal), with the declared SD / CV."""
    draws = [draw_participant(seed)[1] for seed in range(1500)]
    for s in POPULATION:
        v = [d[s.field] for d in draws]
        assert min(v) >= s.low and max(v) <= s.high, s.field
        if s.kind == "uniform":
            assert statistics.fmean(v) == pytest.approx((s.low + s.high) / 2, rel=0.05), s.field
            assert statistics.pstdev(v) == pytest.approx((s.high - s.low) / math.sqrt(12), rel=0.1), s.field
        elif s.kind == "normal":
            assert statistics.fmean(v) == pytest.approx(_default(s), abs=0.1 * s.spread), s.field
            assert statistics.pstdev(v) == pytest.approx(s.spread, rel=0.15), s.field  # clipping narrows a little
        else:
            logs = [math.log(x / _default(s)) for x in v]
            assert statistics.median(logs) == pytest.approx(0.0, abs=0.1 * s.spread), s.field
            assert statistics.pstdev(logs) == pytest.approx(s.spread, rel=0.15), s.field


def test_participants_differ_in_how_they_track() -> None:
    """Two drawn participants, same noise seed, both fully trained: the one with the longest residual
    lag of the first 40 seeds errs more than the one with the shortest (the target moves at up to
    ~400 °/s: every millisecond of lag costs a few tenths of a degree of RMS)."""
    from dataclasses import replace

    from sim_testkit import command, walking_target_deg

    def rms(params: SimParams) -> float:
        params = replace(params, wrist=replace(params.wrist, ff_initial_skill_fraction=1.0, ff_learning_rate_per_s=0.0))
        sim = make_backend("sim", seed=1, sim_params=params)
        sim.open()
        sim.set_condition("walking", "position")
        err = []
        for k in range(15000):
            s = sim.read()
            t = walking_target_deg(sim)
            if k > 3000:
                err.append(s.wrist_angle_deg - t)
            sim.show_target(t)
            sim.write(command())
        return math.sqrt(statistics.fmean(e * e for e in err))

    drawn = {seed: draw_participant(seed) for seed in range(40)}
    slow = max(drawn, key=lambda k: drawn[k][1]["reaction_lag_s"])
    quick = min(drawn, key=lambda k: drawn[k][1]["reaction_lag_s"])
    assert drawn[slow][1]["reaction_lag_s"] > drawn[quick][1]["reaction_lag_s"] + 0.005
    assert rms(drawn[slow][0]) > rms(drawn[quick][0]) + 0.3


def test_make_backend_draws_the_participant_only_when_asked() -> None:
    assert make_backend("sim", seed=9).params == SimParams()  # tests and benchmarks: the default person
    assert make_backend("sim", seed=9, draw_participant=True).params == draw_participant(9)[0]


def test_teleop_run_records_the_drawn_participant(tmp_path, capsys) -> None:  # noqa: ANN001
    from app.cli import main
    from app.recording.reader import read_session

    proto = tmp_path / "p.yaml"
    proto.write_text(SEATED_PROTOCOL)
    assert main(["run", str(proto), "--participant", "P17", "--seed", "17", "--out", str(tmp_path), "--quiet"]) == 0
    path = capsys.readouterr().out.strip().splitlines()[-1]
    model = json.loads(read_session(path).attrs["participant_model_json"])
    assert model["seed"] == 17
    assert model["drawn"] == pytest.approx(draw_participant(17)[1])
    assert model["learned_at_start"] == "naive"


SEATED_PROTOCOL = """
name: tiny
description: one short seated sine
blocks:
  - name: b
    kind: training
    posture: seated
    mode: position
    haptics: false
    trials:
      - name: sine
        duration_s: 3
        trajectory: {sine: {amplitude_deg: 10, frequency_hz: 0.5, window_s: 4}}
"""


def test_the_gui_control_process_runs_the_participant_its_seed_draws() -> None:
    from app.core.params import DeviceParams
    from app.runtime.control.api import ControlConfig
    from app.runtime.control.rig_link import build_backend  # what the control process calls at start

    backend = build_backend(ControlConfig(backend="sim", seed=23), DeviceParams())[0]
    try:
        assert backend.params == draw_participant(23)[0]
    finally:
        backend.close()


def test_the_gui_session_file_records_the_drawn_participant() -> None:
    from app.runtime.setup import _participant_json  # the GUI's open_recorder writes this attribute

    assert json.loads(_participant_json("sim", 23))["drawn"] == pytest.approx(draw_participant(23)[1])
    assert _participant_json("udp", 23) == ""
