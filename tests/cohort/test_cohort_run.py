"""A 4-participant cohort of the two short fixture days on a 2-worker LocalCluster (127.0.0.1, no
dashboard), through `teleop cohort`: the files, the table against a direct computation from the
session files, a failing participant reported with its seed while the others run, and the resume
rule (completed sessions skipped by their status; an interrupted one continued)."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np
import pytest
from scipy import stats

from app.cli import main
from tests.cohort.direct import wrist_errors

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
DAYS = [str(FIXTURES / "cohort_day1.yaml"), str(FIXTURES / "cohort_day2.yaml")]


def _run(out: Path) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(["cohort", *DAYS, "--participants", "4", "--seed", "16", "--vary", "k_t=0.004:0.008",
                   "--workers", "2", "--out", str(out)])
    return rc, err.getvalue()


def _manifest(out: Path) -> dict:
    return json.loads((out / "manifest.json").read_text())


def _files(out: Path) -> dict[str, float]:
    return {str(p.relative_to(out)): p.stat().st_mtime_ns for p in sorted((out / "sessions").rglob("*.h5"))}


@pytest.fixture(scope="module")
def cohort(tmp_path_factory: pytest.TempPathFactory) -> SimpleNamespace:
    out = tmp_path_factory.mktemp("cohort")
    (out / "sessions").mkdir()
    blocker = out / "sessions" / "P003"
    blocker.write_text("a file where P003's session folder must go: its sessions cannot be written\n")
    rc1, err1 = _run(out)
    first = _manifest(out)
    files1 = _files(out)
    csv1 = (out / "analysis" / "cohort.csv").read_text()
    # the failure fixed; P001's day 2 cut short as a crash leaves it (its last trial `running`, the
    # writer gone), without touching the other files
    blocker.unlink()
    p1 = next(p for p in first["participants"] if p["id"] == "P001")
    day2 = p1["sessions"][1]["path"]
    with h5py.File(day2, "a") as f:
        last = sorted(f["trials"])[-1]
        f["trials"][last].attrs["status"] = "running"
        f.attrs["session_status"] = "running"
    files_before_rerun = _files(out)
    rc2, err2 = _run(out)
    return SimpleNamespace(out=out, rc1=rc1, err1=err1, first=first, files1=files1, csv1=csv1, rc2=rc2, err2=err2,
                           second=_manifest(out), files2=_files(out), before=files_before_rerun, day2=day2)


def test_a_failing_participant_is_reported_with_its_seed_and_the_others_run(cohort) -> None:
    assert cohort.rc1 == 3
    by_id = {p["id"]: p for p in cohort.first["participants"]}
    bad = by_id["P003"]
    assert bad["status"] == "failed"
    assert bad["error"]["seed"] == bad["seed"] and bad["error"]["day"] == 1
    assert "P003" in bad["error"]["message"] and bad["error"]["traceback"]
    assert bad["sessions"][1]["status"] == "not_run"  # day 2 never starts from a day 1 that failed
    assert f"seed {bad['seed']}" in cohort.err1 and "FAILED" in cohort.err1
    assert all(by_id[p]["status"] == "completed" for p in ("P001", "P002", "P004"))
    assert len(cohort.files1) == 6  # 3 participants × 2 days
    assert "P003" not in cohort.csv1 and "P001" in cohort.csv1


def test_progress_shows_one_line_per_finished_participant(cohort) -> None:
    lines = [ln for ln in cohort.err1.splitlines() if ln.startswith("[")]
    assert [ln.split("] ")[1].split()[0] for ln in lines] == ["1/4", "2/4", "3/4", "4/4"]


def test_the_cluster_runs_on_two_local_worker_processes(cohort) -> None:
    assert "tcp://127.0.0.1:" in cohort.err1 and "2 worker(s), 2 thread(s)" in cohort.err1


def test_a_rerun_skips_completed_sessions_and_continues_the_rest(cohort) -> None:
    assert cohort.rc2 == 0, cohort.err2
    by_id = {p["id"]: p for p in cohort.second["participants"]}
    assert all(p["status"] == "completed" for p in by_id.values())
    for pid in ("P002", "P004"):
        assert [s["action"] for s in by_id[pid]["sessions"]] == ["skipped (already completed)"] * 2
    assert [s["action"] for s in by_id["P001"]["sessions"]] == ["skipped (already completed)", "resumed from trial 2"]
    assert [s["action"] for s in by_id["P003"]["sessions"]] == ["run", "run"]
    untouched = {k: v for k, v in cohort.before.items() if "P001/day2" not in k}
    assert {k: cohort.files2[k] for k in untouched} == untouched  # skipped files were not rewritten
    assert len(cohort.files2) == 8  # the interrupted session continued in its own file
    with h5py.File(cohort.day2, "r") as f:
        assert f.attrs["session_status"] == "completed"
        assert len(f["trials"]) == 3  # two trials, the interrupted one re-run in a new group


def test_each_session_ran_its_participants_seed_and_drawn_gain(cohort) -> None:
    for p in cohort.second["participants"]:
        for s in p["sessions"]:
            with h5py.File(s["path"], "r") as f:
                assert int(f.attrs["seed"]) == p["seed"] and str(f.attrs["participant"]) == p["id"]
                for g in f["trials"].values():
                    assert json.loads(g.attrs["gains_json"])["k_t"] == pytest.approx(p["gains"]["k_t"], rel=1e-12)


def test_the_table_matches_a_direct_computation_from_the_session_files(cohort) -> None:
    with open(cohort.out / "analysis" / "cohort.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["participant"] for r in rows} == {"P001", "P002", "P003", "P004"}
    people = {p["id"]: p for p in cohort.second["participants"]}
    diffs = []
    for pid, p in sorted(people.items()):
        direct = wrist_errors([s["path"] for s in p["sessions"]])
        table = {(int(r["day"]), r["block"], r["haptics"] == "True"): float(r["value"])
                 for r in rows if r["participant"] == pid and r["metric"] == "wrist_rms_deg"}
        assert table.keys() == direct.keys()
        for k in direct:
            assert table[k] == pytest.approx(direct[k], rel=1e-9)
        on = np.mean([v for (d, b, h), v in direct.items() if h])
        off = np.mean([v for (d, b, h), v in direct.items() if not h])
        diffs.append(on - off)
    group = json.loads((cohort.out / "analysis" / "group_stats.json").read_text())
    h = next(c for c in group["comparisons"] if c["comparison"].startswith("haptics") and c["metric"] == "wrist_rms_deg")
    d = np.array(diffs)
    t = d.mean() / (d.std(ddof=1) / math.sqrt(d.size))
    assert h["n"] == 4
    assert h["mean_diff"] == pytest.approx(d.mean(), rel=1e-9)
    assert h["t"] == pytest.approx(t, rel=1e-9)
    assert h["p_ttest_rel"] == pytest.approx(2 * stats.t.sf(abs(t), 3), rel=1e-6)
    assert h["d_z"] == pytest.approx(d.mean() / d.std(ddof=1), rel=1e-9)


def test_the_report_and_figures_are_written(cohort) -> None:
    a = cohort.out / "analysis"
    html = (a / "report.html").read_text()
    assert "haptics on − off (position)" in html and "day 2 − day 1" in html
    assert "n for 80% power" in html and "simulated power at that n" in html
    assert html.count("data:image/png;base64") == 2  # wrist and ankle angle (no torque trials)
    assert "P003" in html
    for metric in ("wrist_rms_deg", "ankle_rms_deg"):
        assert (a / f"cohort_{metric}.png").stat().st_size > 10_000


def test_every_day_of_a_participant_names_one_learning_state_file(cohort) -> None:
    from app.cohort.job import STATE_FILE, _args
    from app.cohort.run import CohortRequest, build_jobs

    jobs, _, _ = build_jobs(CohortRequest(tuple(DAYS), 2, 16, (), str(cohort.out)))
    for job in jobs:
        paths = {_args(job, s, "").participant_state for s in job.sessions}
        assert paths == {str(cohort.out / "sessions" / job.participant_id / STATE_FILE)}


def test_day_2_starts_from_what_day_1_taught_when_the_participant_learns(cohort) -> None:
    """Runs once the simulated participant has a learning state (`teleop run --participant-state`)."""
    pytest.importorskip("app.runtime.participant_model")
    p2 = next(p for p in cohort.second["participants"] if p["id"] == "P002")  # untouched by the rerun
    models = []
    for s in p2["sessions"]:
        with h5py.File(s["path"], "r") as f:
            models.append(json.loads(f.attrs["participant_model_json"]))
    state = cohort.out / "sessions" / "P002" / "learned_state.json"
    assert [m["state_file"] for m in models] == [str(state)] * 2
    assert models[0]["learned_at_start"] == "naive"
    assert isinstance(models[1]["learned_at_start"], dict)
    assert json.loads(state.read_text())["sessions"] == ["cohort_day1", "cohort_day2"]


def test_a_moved_cohort_folder_is_analysed_from_its_own_files(cohort, tmp_path: Path) -> None:
    import shutil

    moved = tmp_path / "moved"
    shutil.copytree(cohort.out, moved, ignore=shutil.ignore_patterns("analysis"))
    m = _manifest(moved)
    for p in m["participants"]:
        for s in p["sessions"]:
            s["path"] = "/nonexistent/where/it/was/" + Path(s["path"]).name  # the old absolute paths are gone
    (moved / "manifest.json").write_text(json.dumps(m))
    with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
        assert main(["cohort-analyze", str(moved)]) == 0
    assert (moved / "analysis" / "cohort.csv").read_text() == (cohort.out / "analysis" / "cohort.csv").read_text()
