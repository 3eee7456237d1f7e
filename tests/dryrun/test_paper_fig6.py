"""The shipped day-1 and day-2 protocols agree with the paper's protocol as data (docs/paper_fig6.yaml,
from Sec. V-A/B and Fig. 6); every block beyond it is listed as an addition there and marked in the file."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from app.protocol.loader import load_plan
from app.protocol.spec import SineTrajectory, TableTrajectory

ROOT = Path(__file__).resolve().parents[2]
TABLE = yaml.safe_load((ROOT / "docs" / "paper_fig6.yaml").read_text(encoding="utf-8"))
DAYS = {d["protocol"]: d for d in TABLE["days"]}


def _additions(protocol: str) -> set[str]:
    return {a["block"] for a in TABLE["additions"] if a["protocol"] == protocol}


def _blocks(plan):
    """Block name → its trials, in plan order."""
    out: dict[str, list] = {}
    for spec in plan.trials:
        out.setdefault(spec.block, []).append(spec)
    return out


def _matches(spec, cond: dict, blk: dict) -> bool:
    traj = "sine" if isinstance(spec.trajectory, SineTrajectory) else \
        "table" if isinstance(spec.trajectory, TableTrajectory) else "?"
    return (spec.kind == blk["kind"] and spec.posture in blk["postures"] and spec.mode == cond["mode"]
            and spec.haptics == cond["haptics"] and traj == blk["trajectory"] and spec.x_axis == blk["x_axis"]
            and (spec.ilc_on_at_s is not None) == blk["ilc"])


@pytest.mark.parametrize("protocol", sorted(DAYS))
def test_every_block_is_the_papers_or_a_listed_addition_and_in_the_papers_order(protocol):
    day = DAYS[protocol]
    plan = load_plan(ROOT / "protocols" / f"{protocol}.yaml")
    additions = _additions(protocol)
    # the paper's (condition, block) sequence; a run of shipped blocks may map to one paper block
    # ("multiple training trials ... while seated or standing": a seated and a standing block)
    sequence = [(c, b) for c in day["conditions"] for b in c["blocks"]]
    pos = 0
    seen_testing = set()
    for name, specs in _blocks(plan).items():
        if name in additions:
            assert pos == 0, f"{name}: additions come before the paper's blocks"
            continue
        assert len(specs) == TABLE["trials_per_block"], name
        assert len({(s.trajectory.label) for s in specs}) == len(specs), f"{name}: two different trajectories"
        while pos < len(sequence) and not all(_matches(s, *sequence[pos]) for s in specs):
            pos += 1
        assert pos < len(sequence), f"{protocol}: block {name} is neither the paper's (in its order) nor an addition"
        cond, blk = sequence[pos]
        for s in specs:
            assert s.duration_s == TABLE["trial_duration_s"], f"{s.key}: all trials lasted 5 minutes"
            if blk["ilc"]:
                assert s.ilc_on_at_s == TABLE["trial_duration_s"] - TABLE["ilc_last_s"], s.key
        if blk["kind"] == "testing":
            assert [s.trial for s in specs] == blk["trials"]
            seen_testing.add((cond["name"], blk["kind"]))
    assert seen_testing == {(c["name"], "testing") for c in day["conditions"]}, "every condition is tested"


@pytest.mark.parametrize("protocol", sorted(DAYS))
def test_training_is_seated_or_standing_with_various_sines_never_the_testing_trajectories(protocol):
    plan = load_plan(ROOT / "protocols" / f"{protocol}.yaml")
    additions = _additions(protocol)
    training = [s for s in plan.trials if s.kind == "training" and s.block not in additions]
    testing = [s for s in plan.trials if s.kind == "testing"]
    assert training and all(s.posture in ("seated", "standing") for s in training)
    assert all(isinstance(s.trajectory, SineTrajectory) and s.x_axis == "time" for s in training)
    assert len({(s.trajectory.amplitude_deg, s.trajectory.frequency_hz) for s in training}) >= 3
    assert not {s.trajectory.label for s in training} & {s.trajectory.label for s in testing}
    assert all(s.posture == "walking" for s in testing)


@pytest.mark.parametrize("protocol", sorted(DAYS))
def test_additions_are_marked_in_the_protocol_file(protocol):
    lines = (ROOT / "protocols" / f"{protocol}.yaml").read_text(encoding="utf-8").splitlines()
    plan = load_plan(ROOT / "protocols" / f"{protocol}.yaml")
    names = set(_blocks(plan))
    for block in _additions(protocol):
        assert block in names, f"{block}: listed as an addition but not in {protocol}"
        at = lines.index(f"  - name: {block}")
        comment = []
        for line in reversed(lines[:at]):
            if not line.strip().startswith("#"):
                break
            comment.append(line)
        assert any("ADDITION" in c for c in comment), f"{block}: mark it '# ADDITION' above the block"
    if DAYS[protocol]["acclimation_before"]:
        assert any(plan.trials[0].block == b for b in _additions(protocol)), "acclimation first"
