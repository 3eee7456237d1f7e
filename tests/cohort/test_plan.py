"""The cohort's plan: participants drawn from the cohort seed, varied gains, and bad input refused
(exit 2) before anything runs."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from app.cli import main
from app.cohort.plan import PlanError, Vary, draw_participants, parse_vary

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
DAY1 = str(FIXTURES / "cohort_day1.yaml")


def test_participants_are_distinct_seeds_stable_as_the_cohort_grows() -> None:
    small = draw_participants(5, cohort_seed=11)
    big = draw_participants(50, cohort_seed=11)
    assert big[:5] == small
    assert len({p.seed for p in big}) == 50
    assert [p.participant_id for p in small] == ["P001", "P002", "P003", "P004", "P005"]
    assert {p.seed for p in draw_participants(5, cohort_seed=12)}.isdisjoint({p.seed for p in small})


def test_varied_gains_are_uniform_in_the_range_and_seeded() -> None:
    people = draw_participants(400, 3, (Vary("k_t", 0.004, 0.008),))
    k_t = [p.gains["k_t"] for p in people]
    assert all(0.004 <= v <= 0.008 for v in k_t)
    assert 0.0059 < sum(k_t) / len(k_t) < 0.0061  # uniform mean 0.006 (SD of the mean 0.00006)
    assert sum(v < 0.005 for v in k_t) in range(80, 121)  # a quarter of the range: ~100 of 400
    assert draw_participants(400, 3, (Vary("k_t", 0.004, 0.008),)) == people


@pytest.mark.parametrize("text", ["k_t", "k_t=1", "k_t=a:b", "k_t=2:1"])
def test_vary_form_is_checked(text: str) -> None:
    with pytest.raises(PlanError, match="--vary"):
        parse_vary(text)


def test_unknown_gain_lists_the_allowed_ones() -> None:
    with pytest.raises(PlanError, match="allowed: alpha, .*k_t"):
        parse_vary("kt=0:1")


def _cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    rc = main(args)
    return rc, capsys.readouterr().err


def test_a_gain_outside_its_bounds_exits_2_before_anything_runs(tmp_path: Path, capsys) -> None:
    rc, err = _cli(["cohort", DAY1, "--participants", "3", "--vary", "k_t=0.5:1.5", "--out", str(tmp_path / "c")], capsys)
    assert rc == 2
    assert "k_t" in err and "0–0.02" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "c" / "manifest.json").exists() and not (tmp_path / "c" / "sessions").exists()


def test_drawn_gains_go_through_the_protocols_own_checks(tmp_path: Path, capsys) -> None:
    """α near 2 is within α's bounds but drives the ankle beyond its range on this trajectory: the
    protocol loader says so, with the file and line, and nothing runs."""
    out = tmp_path / "c"
    rc, err = _cli(["cohort", DAY1, "--participants", "2", "--vary", "alpha=1.9:2.0", "--out", str(out)], capsys)
    assert rc == 2
    assert "ankle range" in err and "P001" in err and ".yaml:" in err
    assert not (out / "sessions").exists() and not list(out.rglob("*.yaml"))


def test_each_participant_runs_a_copy_of_the_protocol_with_its_gains(tmp_path: Path) -> None:
    from app.cohort.run import CohortRequest, build_jobs

    src = tmp_path / "p.yaml"
    data = yaml.safe_load(Path(DAY1).read_text())
    data["blocks"][1]["gains"] = {"k_t": 0.001}  # a block's own value, which the varied one replaces
    src.write_text(yaml.safe_dump(data))
    jobs, head, people = build_jobs(CohortRequest((str(src),), 3, 5, (Vary("k_t", 0.004, 0.008),), str(tmp_path / "c")))
    from app.protocol.loader import load_plan

    for job, person in zip(jobs, people, strict=True):
        plan = load_plan(job.sessions[0].protocol_path)
        assert {t.gains.k_t for t in plan.trials} == {person.gains["k_t"]}
        assert job.seed == person.seed
    assert head["vary"] == ["k_t=0.004:0.008"]


def test_variants_of_a_day_alternate_and_a_protocol_may_repeat_on_another_day(tmp_path: Path) -> None:
    from app.cohort.run import CohortRequest, build_jobs

    reversed_ = str(FIXTURES / "cohort_day1_reversed.yaml")
    jobs, head, _ = build_jobs(CohortRequest((f"{DAY1},{reversed_}", DAY1), 3, 0, (), str(tmp_path)))
    assert [[s.protocol_name for s in j.sessions] for j in jobs] == [
        ["cohort_day1", "cohort_day1"], ["cohort_day1_reversed", "cohort_day1"], ["cohort_day1", "cohort_day1"]]
    assert all(len({s.session_dir for s in j.sessions}) == 2 for j in jobs)  # one folder per day
    assert [(p["day"], p["variant"], p["name"]) for p in head["protocols"]] == [
        (1, 1, "cohort_day1"), (1, 2, "cohort_day1_reversed"), (2, 1, "cohort_day1")]


def test_a_missing_variant_is_bad_input(tmp_path: Path, capsys) -> None:
    rc, err = _cli(["cohort", f"{DAY1},missing.yaml", "--participants", "2", "--out", str(tmp_path / "c")], capsys)
    assert rc == 2 and "missing.yaml" in err


def test_cohort_analyze_of_a_folder_without_a_manifest_is_bad_input(tmp_path: Path, capsys) -> None:
    rc, err = _cli(["cohort-analyze", str(tmp_path)], capsys)
    assert rc == 2 and "no manifest.json" in err and len(err.strip().splitlines()) == 1
    (tmp_path / "manifest.json").write_text("{not json")
    rc, err = _cli(["cohort-analyze", str(tmp_path)], capsys)
    assert rc == 2 and "not a readable cohort manifest" in err


def test_a_rerun_into_a_folder_of_another_cohort_is_refused(tmp_path: Path, capsys) -> None:
    from app.cohort.manifest import write_manifest

    write_manifest(tmp_path, {"format": "teleop-cohort", "version": 1, "cohort_seed": 99, "vary": [],
                              "protocols": [], "backend": "sim", "participants": []})
    rc, err = _cli(["cohort", DAY1, "--participants", "2", "--out", str(tmp_path)], capsys)
    assert rc == 2 and "holds another cohort" in err and "cohort_seed" in err
    assert not (tmp_path / "sessions").exists()


def test_a_backend_other_than_a_simulated_one_is_refused(tmp_path: Path, capsys) -> None:
    for name, why in (("udp", "not the hardware rig"), ("nosuch", "use one of")):
        rc, err = _cli(["cohort", DAY1, "--participants", "2", "--backend", name, "--out", str(tmp_path / name)], capsys)
        assert rc == 2 and why in err, err
        assert not (tmp_path / name / "manifest.json").exists()


def test_the_same_cohort_is_recognised_by_its_protocols_text_not_their_path(tmp_path: Path) -> None:
    from app.cohort.manifest import ManifestError, check_same_plan

    def head(path: str, sha: str) -> dict:
        return {"cohort_seed": 1, "vary": [], "backend": "sim",
                "protocols": [{"day": 1, "variant": 1, "name": "d1", "path": path, "sha256": sha}]}

    check_same_plan(head("/a/d1.yaml", "x"), head("/b/d1.yaml", "x"), tmp_path)  # moved checkout: same cohort
    with pytest.raises(ManifestError, match="protocols differs"):
        check_same_plan(head("/a/d1.yaml", "x"), head("/a/d1.yaml", "y"), tmp_path)  # the text changed
