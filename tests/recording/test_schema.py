"""The row schema is the one definition of a row: the loop's row builder puts every field where the
schema says, and every column's `source` names a real field of what the builder is given."""

from __future__ import annotations

from dataclasses import fields

from app.core.samples import ControlOutput, RigCommand, SensorSample
from app.recording.schema import COLUMN_OFFSETS, COLUMNS, ROW_FIELDS, ROW_LEN, descriptor
from app.runtime.row import build_row


def _distinct_inputs():
    """Inputs whose every scalar is a different number (flags: the row's 1.0/0.0 are checked apart)."""
    counter = iter(range(1000, 2000))

    def v() -> float:
        return float(next(counter))

    def v3() -> tuple[float, float, float]:
        return (v(), v(), v())

    sensors = SensorSample(v(), 7, v(), v3(), v3(), v3())
    command = RigCommand(v(), v3(), True)
    control = ControlOutput(v(), command, v(), v(), v(), v(), v3(), v3(), v(), v(),
                            True, False, True, False, True, v())
    loop = {"t_s": v(), "target_deg": v(), "display_x": v(), "late_s": v(), "reference": v(), "measured": v()}
    return sensors, control, command, loop


def test_every_column_of_the_built_row_holds_the_field_its_source_names() -> None:
    sensors, control, command, loop = _distinct_inputs()
    row = build_row(loop["t_s"], sensors, control, command, loop["target_deg"], loop["display_x"],
                    loop["late_s"], loop["reference"], loop["measured"])
    assert len(row) == ROW_LEN == len(ROW_FIELDS)
    objects = {"sensors": sensors, "control": control, "command": command}
    for col in COLUMNS:
        where, name = col.source.split(".")
        expected = loop[name] if where == "loop" else getattr(objects[where], name)
        got = row[COLUMN_OFFSETS[col.name]:COLUMN_OFFSETS[col.name] + col.width]
        if col.kind == "bool":
            assert got == (1.0 if expected else 0.0,), col.name
        else:
            assert got == (tuple(expected) if col.width == 3 else (expected,)), col.name


def test_sources_name_real_fields_and_every_input_field_is_recorded_or_known() -> None:
    names = {"sensors": {f.name for f in fields(SensorSample)},
             "control": set(ControlOutput.FIELDS),
             "command": set(RigCommand.FIELDS)}
    used = {(c.source.split(".")[0], c.source.split(".")[1]) for c in COLUMNS}
    for where, name in used:
        if where != "loop":
            assert name in names[where], f"{where}.{name}"
    # what a row deliberately leaves out (time stamps kept by the loop, the nested command, flags)
    not_recorded = {("control", "t_s"), ("control", "command"),
                    ("control", "ramp"), ("command", "drives_enabled")}
    every = {(w, n) for w, ns in names.items() for n in ns}
    assert every - used == not_recorded


def test_the_descriptor_gives_each_trial_its_units() -> None:
    walking = {c.name: c for c in descriptor("gait", "position")}
    sine = {c.name: c for c in descriptor("time", "position")}
    bench = {c.name: c for c in descriptor("time", "ankle_position_response")}
    assert walking["display_x"].units == "%" and sine["display_x"].units == "s"
    assert walking["benchtop_reference"].units == "-" and bench["benchtop_reference"].units == "deg"
    assert [c.name for c in walking.values()] == [c.name for c in COLUMNS]
    assert all(walking[c.name].offset == COLUMN_OFFSETS[c.name] for c in COLUMNS)
