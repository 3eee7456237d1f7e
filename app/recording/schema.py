"""The telemetry row schema: every 1 kHz column of a trial, in order, with its dtype, unit and meaning.

This module is the one definition the whole path reads: the trial loop's row builder
(`app/runtime/row.py`), the recorder (one dataset per column), the shared-memory ring to the GUI
(one float64 per scalar), the GUI's live buffers, the in-memory sink, the analysis and the dataset
table of `docs/recording_format.md` (kept equal to `markdown_table()` by a test;
`python tools/gen_docs.py` rewrites it). A `TrialStart` record carries `descriptor(...)`, the
columns with the units they take in that trial, so a subscriber needs no module constants.

A row is a flat tuple of floats, one per scalar: a column of `width` 3 (heel, lateral toe, medial toe)
takes three consecutive scalars `name[0]`, `name[1]`, `name[2]`; a `bool` column is 1.0 or 0.0.
Nothing here touches a file.
"""

from __future__ import annotations

from dataclasses import dataclass

from app.core.benchtop import REFERENCE_UNITS


@dataclass(frozen=True)
class Column:
    """One 1 kHz dataset of a trial group: `width` consecutive scalars of a row."""

    name: str
    width: int
    """1 for an (N,) dataset, 3 for an (N, 3) per-digit dataset (heel, lateral toe, medial toe)."""
    kind: str
    """`f8` (float64, fill NaN) or `bool` (stored as a boolean dataset, fill false)."""
    units: str
    """The dataset's `units` attribute; `display_x` and `benchtop_reference` take theirs from the
    trial (`column_units`)."""
    source: str
    """Where the row builder takes the value from: `sensors.<field>` (the rig's sample), `control.<field>`
    (the controller's output), `command.<field>` (the rig command), or `loop.<name>` (the trial loop)."""
    description: str
    """One line for the format's documentation."""


COLUMNS: tuple[Column, ...] = (
    Column("time_s", 1, "f8", "s", "loop.t_s", "time since trial start"),
    Column("wrist_angle_deg", 1, "f8", "deg", "sensors.wrist_angle_deg", "measured wrist angle, extension +"),
    Column("wrist_desired_deg", 1, "f8", "deg", "loop.target_deg", "target shown on the participant screen"),
    Column("wrist_torque_cmd_nm", 1, "f8", "N·m", "command.wrist_torque_cmd_nm",
           "wrist exoskeleton torque command, extension +"),
    Column("ankle_angle_deg", 1, "f8", "deg", "control.ankle_angle_deg", "measured ankle angle, dorsiflexion +"),
    Column("ankle_desired_deg", 1, "f8", "deg", "control.ankle_desired_deg",
           "desired ankle angle (NaN in torque mode)"),
    Column("ankle_torque_nm", 1, "f8", "N·m", "control.ankle_torque_nm", "measured ankle torque, plantarflexion +"),
    Column("ankle_torque_desired_nm", 1, "f8", "N·m", "control.ankle_torque_desired_nm",
           "desired ankle torque, Eq. 3 (NaN in position mode)"),
    Column("digit_angle_deg", 3, "f8", "deg", "sensors.digit_angle_deg", "digit encoders: heel, lateral toe, medial toe"),
    Column("digit_desired_deg", 3, "f8", "deg", "control.digit_desired_deg", "desired digit angles; NaN in torque mode"),
    Column("digit_torque_nm", 3, "f8", "N·m", "sensors.digit_torque_nm", "digit strain gauges, loading +"),
    Column("digit_torque_desired_nm", 3, "f8", "N·m", "control.digit_torque_desired_nm",
           "desired digit torques; NaN in position mode"),
    Column("motor_angle_deg", 3, "f8", "deg", "sensors.motor_angle_deg", "motor drum encoders"),
    Column("motor_angle_cmd_deg", 3, "f8", "deg", "command.motor_angle_cmd_deg", "motor drum commands"),
    Column("gait_phase_pct", 1, "f8", "%", "control.gait_phase_pct", "estimated percent gait"),
    Column("stance_phase_pct", 1, "f8", "%", "control.stance_phase_pct", "estimated percent stance (100 in swing)"),
    Column("display_x", 1, "f8", "%", "loop.display_x",
           "x coordinate of the participant display (percent gait/stance, or seconds in the window); "
           "`units` is `%` or `s` by the trial's `x_axis`"),
    Column("heel_strike", 1, "bool", "bool", "control.heel_strike", "true on the tick a heel strike was detected"),
    Column("in_stance", 1, "bool", "bool", "control.in_stance", "stance estimate"),
    Column("ilc_on", 1, "bool", "bool", "control.ilc_on", "iterative learning on"),
    Column("haptics_on", 1, "bool", "bool", "control.haptics_on", "haptic feedback on"),
    Column("safe", 1, "bool", "bool", "control.safe", "safety layer holding the safe state"),
    Column("late_s", 1, "f8", "s", "loop.late_s", "how late the tick started (0 with the virtual clock)"),
    Column("benchtop_reference", 1, "f8", "-", "loop.reference",
           "a benchtop test's input (the reference that replaced the wrist, app/core/benchtop.py): ankle "
           "angle in `deg` (ankle_position_response), digit torque in `N·m` (ankle_torque_response), known "
           "applied torque in `N·m` (ankle_torque_accuracy), wrist torque in `N·m` (wrist_torque_response), "
           "hanging mass in `kg`, negative for flexion (wrist_static_torque); `units` is that unit. NaN "
           "(units `-`) in every other trial"),
    Column("benchtop_measured", 1, "f8", "N·m", "loop.measured",
           "the benchtop rig's independent measurement: the 6-axis F/T sensor's torque "
           "(wrist_torque_response), the known torque the hanging mass applies, angle-compensated, as the "
           "torque the exoskeleton must supply (wrist_static_torque, extension +), the known torque applied "
           "at each digit (ankle_torque_accuracy); NaN otherwise"),
    Column("target_tick", 1, "f8", "tick", "sensors.counter",
           "the rig's tick counter of the sample (the real-time target's over UDP, the simulated rig's own "
           "otherwise); a whole number, repeated on a tick that reused a stale sample"),
    Column("target_time_s", 1, "f8", "s", "sensors.t_s",
           "the rig's time stamp of the sample (the target's clock over UDP), to align with other recordings"),
)
"""Every dataset of a trial, in row order."""


def _row_fields() -> tuple[str, ...]:
    names: list[str] = []
    for col in COLUMNS:
        if col.width == 1:
            names.append(col.name)
        else:
            names.extend(f"{col.name}[{i}]" for i in range(col.width))
    return tuple(names)


ROW_FIELDS: tuple[str, ...] = _row_fields()
"""Every scalar of a row, in order: `time_s`, …, `digit_angle_deg[0]`, `[1]`, `[2]`, …"""
ROW_LEN = len(ROW_FIELDS)
FIELD_INDEX: dict[str, int] = {name: i for i, name in enumerate(ROW_FIELDS)}
"""Index in a row of each scalar (`ROW_FIELDS` order)."""
COLUMN_OFFSETS: dict[str, int] = {}
"""Index in a row of each dataset's first scalar."""
_offset = 0
for _col in COLUMNS:
    COLUMN_OFFSETS[_col.name] = _offset
    _offset += _col.width
del _offset, _col
BY_NAME: dict[str, Column] = {c.name: c for c in COLUMNS}
BOOL_COLUMNS: tuple[str, ...] = tuple(c.name for c in COLUMNS if c.kind == "bool")
TRIPLE_COLUMNS: tuple[str, ...] = tuple(c.name for c in COLUMNS if c.width == 3)


def display_units(x_axis: str) -> str:
    """Units of `display_x`: seconds within the window for the time axis, percent otherwise."""
    return "s" if x_axis == "time" else "%"


def reference_units(mode: str) -> str:
    """Units of `benchtop_reference`: the benchtop test's (deg, N·m or kg); `-` in other trials (all NaN)."""
    return REFERENCE_UNITS.get(mode, "-")


def column_units(col: Column, x_axis: str, mode: str) -> str:
    """The `units` attribute a trial's dataset gets (two depend on the trial)."""
    if col.name == "display_x":
        return display_units(x_axis)
    if col.name == "benchtop_reference":
        return reference_units(mode)
    return col.units


@dataclass(frozen=True)
class ColumnDescriptor:
    """A column as one trial's subscribers see it: its name, width, kind and this trial's units."""

    name: str
    width: int
    kind: str
    units: str
    offset: int
    """Index of its first scalar in a row."""


def descriptor(x_axis: str, mode: str) -> tuple[ColumnDescriptor, ...]:
    """The columns of a trial with this x axis and mode, in row order (carried by `TrialStart`)."""
    return tuple(ColumnDescriptor(c.name, c.width, c.kind, column_units(c, x_axis, mode), COLUMN_OFFSETS[c.name])
                 for c in COLUMNS)


def markdown_table() -> str:
    """The dataset table of docs/recording_format.md, generated from `COLUMNS`."""
    lines = ["| dataset | shape | units | meaning |", "|---|---|---|---|"]
    for c in COLUMNS:
        shape = "(N,)" if c.width == 1 else f"(N,{c.width})"
        units = {"display_x": "% or s", "benchtop_reference": "by test"}.get(c.name, c.units)
        lines.append(f"| `{c.name}` | {shape} | {units} | {c.description} |")
    return "\n".join(lines) + "\n"
