"""The broken-protocol corpus: each file has one kind of mistake and gets exactly its message and line.

Messages read `FILE:LINE: field.path: what is wrong and what is allowed` (docs/protocols.md).
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from app.protocol.loader import ProtocolError, check_protocol, load_plan, validate_paths

HERE = Path(__file__).parent
BROKEN = HERE / "broken"
REPO = HERE.parents[1]

# file -> [(line, "field.path: message")], in the order reported (by line)
EXPECTED: dict[str, list[tuple[int, str]]] = {
    "unknown_key.yaml": [(8, "blocks[0].hapitcs: unknown field 'hapitcs'; did you mean 'haptics'?")],
    "unknown_gain.yaml": [(4, "gains.k_alpha: unknown field 'k_alpha'; did you mean 'alpha'?")],
    "wrong_type.yaml": [(11, "blocks[0].trials[0].duration_s: must be a number, got the text 'five minutes'")],
    "haptics_not_bool.yaml": [(8, "blocks[0].haptics: must be true or false, got the text 'yes please'")],
    "missing_mode.yaml": [(4, "blocks[0].mode: missing; set it on the block, in defaults or on every trial "
                              "(allowed: position, torque, ankle_torque_response, ankle_position_response, "
                              "wrist_torque_response, wrist_static_torque, ankle_torque_accuracy)")],
    "missing_trial_name.yaml": [(9, "blocks[0].trials[0].name: missing; give the trial a name")],
    "missing_blocks.yaml": [(1, "blocks: missing; a protocol needs at least one block with trials")],
    "empty_trials.yaml": [(8, "blocks[0].trials: must be a non-empty list, got an empty list; "
                              "a block needs at least one trial")],
    "missing_trajectory_file.yaml": [(10, "blocks[0].trials[0].trajectory: file 'pasive_walking.csv' not found "
                                          "next to the protocol or in trajectories/; did you mean "
                                          "'passive_walking.csv'?")],
    "unreadable_trajectory.yaml": [(10, "blocks[0].trials[0].trajectory: csv/not_utf8.csv is not UTF-8 text; "
                                        "save it as a plain UTF-8 CSV")],
    "csv_bad_header.yaml": [(10, "blocks[0].trials[0].trajectory: csv/bad_header.csv line 2: header is "
                                 "'pct,wrist'; the first line after the comments must be exactly 'pct,wrist_deg'")],
    "csv_nan.yaml": [(10, "blocks[0].trials[0].trajectory: csv/nan.csv line 5: wrist_deg is nan; "
                          "every value must be a finite number")],
    "csv_non_numeric.yaml": [(10, "blocks[0].trials[0].trajectory: csv/non_numeric.csv line 5: "
                                  "wrist_deg 'five' is not a number")],
    "csv_pct_short.yaml": [(10, "blocks[0].trials[0].trajectory: csv/pct_short.csv line 6: pct ends at 90; "
                                "the last row must be pct 100")],
    "csv_pct_not_increasing.yaml": [(10, "blocks[0].trials[0].trajectory: csv/pct_not_increasing.csv line 5: "
                                         "pct 25 does not increase (previous row: 50); pct must strictly increase "
                                         "from 0 to 100")],
    "csv_missing_x_axis.yaml": [(10, "blocks[0].trials[0].trajectory: csv/no_x_axis.csv: no '# x_axis: ...' "
                                     "comment line before the header; add '# x_axis: gait' or '# x_axis: stance'")],
    "csv_beyond_wrist_range.yaml": [(10, "blocks[0].trials[0].trajectory: csv/beyond_wrist_range.csv line 7: "
                                         "wrist_deg -90 is beyond the wrist range of ±75° (2 of 5 rows are); "
                                         "keep every wrist_deg within ±75°")],
    "sine_beyond_wrist_range.yaml": [(10, "blocks[0].trials[0].trajectory: the sine reaches 80° "
                                          "(|offset_deg| + amplitude_deg), beyond the wrist range of ±75°")],
    "ankle_range.yaml": [(12, "blocks[0].trials[0].trajectory: in position mode the ankle target alpha·wrist "
                              "reaches 27.4° (alpha 1 × 27.4° at passive_walking.csv line 64), beyond the ankle "
                              "range of ±19°; lower alpha or the trajectory")],
    "x_axis_mismatch.yaml": [(8, "blocks[0].x_axis: is 'stance' but passive_walking.csv is against gait (its "
                                 "'# x_axis: gait' line); use x_axis: gait or leave x_axis out")],
    "sine_with_gait_axis.yaml": [(10, "blocks[0].trials[0].x_axis: is 'gait' but blocks[0].trials[0].trajectory "
                                      "is an inline sine, which runs against time; use x_axis: time or leave "
                                      "x_axis out")],
    "gait_table_seated.yaml": [(10, "blocks[0].trials[0].trajectory: runs against percent gait, which needs heel "
                                    "strikes, but blocks[0].posture is 'seated'; seated and standing trials "
                                    "follow an inline sine")],
    "ilc_longer_than_trial.yaml": [(9, "blocks[0].ilc.last_s: is 90 s but blocks[0].trials[0].duration_s is "
                                       "60 s; last_s must be at most the trial's duration_s")],
    "ilc_on_torque.yaml": [(11, "blocks[0].trials[0].ilc: iterative learning (Eq. 1) only works in position "
                                "mode, but blocks[0].mode is 'torque'; set ilc: null for torque trials")],
    "gains_out_of_bounds.yaml": [(9, "blocks[0].gains.k_l: must be within 0–1, got 1.5")],
    "gains_safety_loosened.yaml": [
        (4, "gains.wrist_torque_rate_max_nm_s: must be within 0–40 N·m/s (a protocol may only tighten it), got 1e+300"),
        (5, "gains.overrun_limit_s: must be within 0–0.005 s (a protocol may only tighten it), got 1e+300"),
        (6, "gains.stale_ticks: must be within 1–20 ticks (a protocol may only tighten it), got 1000000000")],
    "device_invalid.yaml": [(4, "device.wrist_torque_max_nm: must be positive, got 0.0")],
    "device_constant_set.yaml": [(4, "device.capstan_ratio: a physical constant of the device, set in the rig "
                                     "file (rigs/*.yaml, device:); a protocol may only lower a limit: "
                                     "wrist_torque_max_nm, wrist_range_deg, ankle_range_deg, toe_torque_max_nm, "
                                     "heel_torque_max_nm, motor_velocity_max_deg_s")],
    "device_limit_raised.yaml": [(4, "device.ankle_range_deg: 25 is above the device's built-in 19; a protocol "
                                     "may lower a device limit, never raise it")],
    "torque_limit_above_device.yaml": [(5, "defaults.gains.wrist_torque_limit_nm: 1.5 N·m is above the device's "
                                           "maximum of 1.0 N·m")],
    "duplicate_block_names.yaml": [(12, "blocks[1].name: duplicate name 'walking' (first at line 8); block names "
                                        "must be unique in a protocol")],
    "duplicate_trial_names.yaml": [(11, "blocks[0].trials[1].name: duplicate name 'passive' (first at line 9); "
                                        "trial names must be unique within a block")],
    "duplicate_key.yaml": [(8, "blocks[0].mode: duplicate key (first at line 7); each field may appear once")],
    "invalid_kind.yaml": [(5, "blocks[0].kind: 'practice' is not a valid kind; allowed: training, testing, "
                              "benchtop")],
    "invalid_posture.yaml": [(6, "blocks[0].posture: 'walkng' is not a valid posture; allowed: seated, standing, "
                                 "walking, benchtop (did you mean 'walking'?)")],
    "invalid_mode.yaml": [(4, "defaults.mode: 'positon' is not a valid mode; allowed: position, torque, "
                              "ankle_torque_response, ankle_position_response, wrist_torque_response, "
                              "wrist_static_torque, ankle_torque_accuracy (did you mean 'position'?)")],
    "invalid_x_axis.yaml": [(11, "blocks[0].trials[0].x_axis: 'gaits' is not a valid x_axis; allowed: gait, "
                                 "stance, time (did you mean 'gait'?)")],
    "benchtop_walking.yaml": [(6, "blocks[0].posture: is 'walking' but blocks[0].kind is 'benchtop'; benchtop "
                                  "tests use posture: benchtop")],
    "yaml_syntax.yaml": [(10, "syntax: YAML syntax error: mapping values are not allowed here; check the "
                              "indentation (spaces, not tabs) and the ': ' after each key")],
    "empty.yaml": [(1, "protocol: the file is empty; a protocol needs name, description and blocks")],
    "not_a_mapping.yaml": [(1, "protocol: must be a mapping with name, description and blocks at the top level")],
    "many_mistakes.yaml": [
        (4, "defaults.duraton_s: unknown field 'duraton_s'; did you mean 'duration_s'?"),
        (12, "blocks[0].trials[0].trajectory.sine.frequency_hz: must be positive and at most 20 Hz, got -1"),
        (17, "blocks[1].ilc: iterative learning (Eq. 1) only works in position mode, but blocks[1].mode is "
             "'torque'; set ilc: null for torque trials"),
        (21, "blocks[1].trials[1].name: duplicate name 'more' (first at line 19); trial names must be unique "
             "within a block"),
    ],
}


def test_the_corpus_is_complete_and_large_enough() -> None:
    on_disk = {p.name for p in BROKEN.glob("*.yaml")}
    assert on_disk == set(EXPECTED), "every broken protocol needs its expected messages here"
    assert len(on_disk) >= 15


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_broken_protocol_gives_its_exact_message_and_line(name: str) -> None:
    path = BROKEN / name
    with pytest.raises(ProtocolError) as caught:
        load_plan(path)
    assert caught.value.messages == [f"{path}:{line}: {text}" for line, text in EXPECTED[name]]


def test_file_name_appears_as_given() -> None:
    """A relative path given by the user is echoed as typed, so editors can jump to FILE:LINE."""
    relative = Path("tests/protocol/broken/unknown_key.yaml")
    messages = check_protocol(REPO / relative)
    assert messages[0].startswith(f"{REPO / relative}:8: ")


def test_validate_paths_reports_every_file_and_nothing_for_good_ones() -> None:
    good = sorted((REPO / "protocols").glob("*.yaml"))
    bad = [BROKEN / "unknown_key.yaml", BROKEN / "many_mistakes.yaml"]
    messages = validate_paths([*good, *bad])
    assert len(messages) == 5
    assert messages[0].startswith(f"{bad[0]}:8:")
    assert all(m.startswith(str(bad[1])) for m in messages[1:])
    assert validate_paths(good) == []


def test_missing_protocol_file_is_a_message() -> None:
    missing = BROKEN / "does_not_exist.yaml"
    assert check_protocol(missing) == [f"{missing}:1: protocol: cannot read the file: No such file or directory"]


def _mutations(text: str, rng: random.Random) -> str:
    lines = text.splitlines()
    i = rng.randrange(len(lines))
    choice = rng.randrange(6)
    if choice == 0:
        del lines[i]
    elif choice == 1:
        lines[i] = lines[i][: rng.randrange(len(lines[i]) + 1)]
    elif choice == 2:
        lines.insert(i, lines[rng.randrange(len(lines))])
    elif choice == 3:
        lines[i] = "  " + lines[i]
    elif choice == 4:
        lines[i] = lines[i].replace(": ", ": [", 1)
    else:
        junk = rng.choice(["null", "-1", "nan", "{}", "[]", "true", "'x'", "1e999", "!!binary AAAA", "*nope"])
        lines[i] = lines[i].split(":")[0] + ": " + junk if ":" in lines[i] else junk
    return "\n".join(lines) + "\n"


def test_no_traceback_for_randomly_broken_protocols(tmp_path: Path) -> None:
    """Seeded mutations of the shipped protocols: each either loads or gives located messages, never a crash."""
    rng = random.Random(20240603)
    sources = [p.read_text(encoding="utf-8") for p in sorted((REPO / "protocols").glob("*.yaml"))]
    path = tmp_path / "mutant.yaml"
    failures = 0
    for _ in range(150):
        path.write_text(_mutations(rng.choice(sources), rng), encoding="utf-8")
        try:
            load_plan(path)
        except ProtocolError as exc:
            failures += 1
            assert exc.messages
            for message in exc.messages:
                assert message.startswith(f"{path}:"), message
                assert message.split(":")[1].isdigit(), message
                assert "internal error" not in message, message
    assert failures > 50  # the mutations do break most files
