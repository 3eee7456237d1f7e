"""Learning carried across sessions: `teleop run --seed N --participant-state FILE` (day 1 → day 2 of
one participant), and what a carried state does to the next session's tracking."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from app.cli import main
from app.devices.sim.learning_state import FORMAT
from app.devices.sim.params import SimParams, WristSimParams
from app.recording.reader import read_session

WALKING_PROTOCOL = """
name: {name}
description: one short walking trial
blocks:
  - name: walk
    kind: testing
    posture: walking
    mode: position
    haptics: false
    x_axis: gait
    trials:
      - name: passive
        duration_s: {duration}
        trajectory: passive_walking.csv
"""


def _run(tmp_path, capsys, name: str, seed: int, state, duration: float = 4.0) -> tuple[int, str, str]:  # noqa: ANN001
    proto = tmp_path / f"{name}.yaml"
    proto.write_text(WALKING_PROTOCOL.format(name=name, duration=duration))
    rc = main(["run", str(proto), "--participant", f"P{seed}", "--seed", str(seed), "--out", str(tmp_path / "out"), "--quiet",
               "--participant-state", str(state)])
    out, err = capsys.readouterr()
    return rc, out.strip().splitlines()[-1] if out.strip() else "", err


def test_day1_writes_the_state_day2_starts_from_it(tmp_path, capsys) -> None:  # noqa: ANN001
    state = tmp_path / "p7.json"
    rc, day1, _ = _run(tmp_path, capsys, "day1", 7, state)
    assert rc == 0 and state.exists()
    after1 = json.loads(state.read_text())
    assert after1["format"] == FORMAT and after1["seed"] == 7 and after1["sessions"] == ["day1"]
    # the participant walked the whole trial (4 s): that much walking practice, and learned some
    assert after1["walking_practice_s"] == pytest.approx(4.0, abs=0.01)
    model1 = json.loads(read_session(day1).attrs["participant_model_json"])
    assert model1["learned_at_start"] == "naive"
    assert after1["anticipation_skill"] > model1["drawn"]["ff_initial_skill_fraction"]

    rc, day2, _ = _run(tmp_path, capsys, "day2", 7, state)
    assert rc == 0
    model2 = json.loads(read_session(day2).attrs["participant_model_json"])
    assert model2["learned_at_start"] == {k: after1[k] for k in ("anticipation_skill", "walking_practice_s")}
    assert model2["taught_by"] == ["day1"]
    after2 = json.loads(state.read_text())
    assert after2["walking_practice_s"] == pytest.approx(8.0, abs=0.01)
    assert after2["anticipation_skill"] > after1["anticipation_skill"]
    assert after2["sessions"] == ["day1", "day2"]


def test_another_participants_state_or_a_broken_file_is_refused_with_what_to_fix(tmp_path, capsys) -> None:  # noqa: ANN001
    state = tmp_path / "p7.json"
    assert _run(tmp_path, capsys, "day1", 7, state)[0] == 0
    rc, _, err = _run(tmp_path, capsys, "day2", 8, state)
    assert rc == 2
    line = err.strip().splitlines()[-1]
    assert str(state) in line and "seed" in line and "--seed 8" in line
    assert not list((tmp_path / "out").glob("*day2*")), "nothing is recorded for a refused run"
    state.write_text("{not json")
    rc, _, err = _run(tmp_path, capsys, "day2", 7, state)
    assert rc == 2 and str(state) in err and "delete it" in err
    state.write_text(json.dumps({"format": FORMAT, "version": 1, "seed": 7, "anticipation_skill": 1.5,
                                 "walking_practice_s": 3.0}))
    rc, _, err = _run(tmp_path, capsys, "day2", 7, state)
    assert rc == 2 and "anticipation_skill" in err and "0-1" in err


def test_a_carried_state_makes_the_next_session_track_better() -> None:
    """Day 1 of a fast learner, then day 2 from its carried state vs the same day 2 naive: the
    carried participant anticipates, the naive one chases the delayed screen (several times the error)."""
    import math
    import statistics

    from sim_testkit import command, walking_target_deg

    from app.devices.sim.backend import SimBackend

    params = SimParams(wrist=replace(WristSimParams(), ff_learning_rate_per_s=1.0 / 10.0))

    def walk(sim: SimBackend, ticks: int) -> float:
        sim.set_condition("walking", "position")
        err = []
        for k in range(ticks):
            s = sim.read()
            t = walking_target_deg(sim)
            if k > 2000:
                err.append(s.wrist_angle_deg - t)
            sim.show_target(t)
            sim.write(command())
        return math.sqrt(statistics.fmean(e * e for e in err))

    day1 = SimBackend(seed=4, params=params)
    day1.open()
    walk(day1, 30000)
    carried = day1.participant_learned_state()

    trained = SimBackend(seed=5, params=params)
    trained.open()
    trained.restore_participant_learned_state(carried)
    naive = SimBackend(seed=5, params=params)
    naive.open()
    # 3 s of day 2: too short for the naive one to learn much (w: 0.6 → 0.7)
    e_trained, e_naive = walk(trained, 5000), walk(naive, 5000)
    assert e_trained < 0.5 * e_naive


def test_an_aborted_session_still_writes_what_was_learned(tmp_path) -> None:  # noqa: ANN001
    """Ctrl+C in the middle of a paced trial: the run ramps out (exit 130) and the state file keeps
    the walking practice done before the stop."""
    import os
    import re
    import signal
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    proto = tmp_path / "long.yaml"
    proto.write_text(WALKING_PROTOCOL.format(name="long", duration=60.0))
    state = tmp_path / "p3.json"
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "app", "run", str(proto), "--participant", "P3", "--seed", "3", "--out", str(out),
                             "--speed", "realtime", "--participant-state", str(state)],
                            cwd=root, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONPATH": str(root)})
    # the run's own first progress line says the trial is under way (the session file alone appears
    # during set-up, before Ctrl+C is handled: a SIGINT then was a race the test lost under load)
    seen = []
    for line in proc.stderr:
        seen.append(line)
        if re.search(r"\]\s+\d+/\d+ s\s+session", line):
            break
    assert proc.poll() is None, "the session never started: " + "".join(seen)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    saved = json.loads(state.read_text())
    assert saved["sessions"] == ["long"]
    assert 0.0 <= saved["walking_practice_s"] < 60.0
