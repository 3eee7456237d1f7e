"""Trajectory CSV files -> `TableTrajectory`, with every format problem reported by line.

Format (docs/protocols.md):

    # any number of comment lines: provenance, attribution ...
    # x_axis: gait            (or stance; required)
    pct,wrist_deg
    0,0.0
    ...
    100,0.0

`pct` runs from exactly 0 to exactly 100 and strictly increases; `wrist_deg` is the desired wrist
angle in degrees (extension positive). Blank lines are ignored. Range checks that depend on the
device and gains (wrist range, α·wrist within the ankle range) are done by the protocol loader.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from app.core.vocabulary import XAxis
from app.protocol.spec import TableTrajectory
from app.protocol.textfile import CSV_MAX_BYTES, InputFileError, read_text_file

TABLE_X_AXES: tuple[str, ...] = (str(XAxis.GAIT), str(XAxis.STANCE))
HEADER = "pct,wrist_deg"
MAX_PROBLEMS_PER_FILE = 10
_X_AXIS_RE = re.compile(r"^#\s*x_axis\s*:\s*(.*?)\s*$")
_NUMBER_RE = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?", re.ASCII)
"""A plain decimal number (exponent allowed); not `1_0`, `0x10`, other scripts' digits, `nan`."""
_NOT_FINITE = ("nan", "+nan", "-nan", "inf", "+inf", "-inf", "infinity", "+infinity", "-infinity")


@dataclass(frozen=True)
class LoadedTable:
    """A parsed table plus what messages need: how the protocol named it and each row's line."""

    table: TableTrajectory
    shown: str
    """The file as the protocol wrote it, for messages."""
    row_lines: tuple[int, ...]
    """1-based line in the CSV of each row of `table.pct`."""


def read_table(path: Path, shown: str) -> tuple[LoadedTable | None, list[str]]:
    """Read and check one trajectory CSV. Returns (table, []) or (None, problems).

    Each problem reads `SHOWN line N: what is wrong; what is allowed`.
    """
    try:
        text = read_text_file(path, CSV_MAX_BYTES, "a trajectory CSV (trajectories/*.csv)")
    except InputFileError as exc:
        if exc.not_utf8:
            return None, [f"{shown} is not UTF-8 text; save it as a plain UTF-8 CSV"]
        return None, [f"{shown}: {exc}"]
    return parse_table(text, path.name, shown)


def parse_table(text: str, name: str, shown: str) -> tuple[LoadedTable | None, list[str]]:
    """Parse CSV text (see module docstring); `name` becomes `TableTrajectory.name`."""
    problems: list[str] = []
    comments: list[str] = []
    x_axis: str | None = None
    header_seen = False
    pct: list[float] = []
    wrist: list[float] = []
    lines: list[int] = []
    bad_rows = False

    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            comments.append(line[1:].strip())
            match = _X_AXIS_RE.match(line)
            if match and not header_seen:
                value = match.group(1)
                if value in TABLE_X_AXES:
                    x_axis = value
                else:
                    problems.append(f"{shown} line {number}: '# x_axis: {value}' is not allowed; "
                                    f"use one of: {', '.join(TABLE_X_AXES)}")
                    x_axis = ""
            continue
        if not header_seen:
            header_seen = True
            if line.replace(" ", "") != HEADER:
                problems.append(f"{shown} line {number}: header is {line!r}; the first line after the "
                                f"comments must be exactly '{HEADER}'")
            continue
        row = _parse_row(line, number, shown, problems)
        if row is None:
            bad_rows = True
        else:
            pct.append(row[0])
            wrist.append(row[1])
            lines.append(number)

    if x_axis is None:
        problems.insert(0, f"{shown}: no '# x_axis: ...' comment line before the header; "
                           f"add '# x_axis: gait' or '# x_axis: stance'")
    if not header_seen:
        problems.append(f"{shown}: no header and no rows; expected '{HEADER}' then rows from 0 to 100")
    elif bad_rows:
        pass  # the pct checks would only repeat the row problems above
    elif len(pct) < 2:
        problems.append(f"{shown}: needs at least two rows (pct 0 and pct 100), found {len(pct)}")
    else:
        _check_pct(pct, lines, shown, problems)

    if problems:
        if len(problems) > MAX_PROBLEMS_PER_FILE:
            extra = len(problems) - MAX_PROBLEMS_PER_FILE
            problems = problems[:MAX_PROBLEMS_PER_FILE] + [f"{shown}: ... and {extra} more problems in this file"]
        return None, problems
    table = TableTrajectory(name=name, x_axis=str(x_axis), pct=tuple(pct), wrist_deg=tuple(wrist),
                            source="\n".join(comments))
    return LoadedTable(table, shown, tuple(lines)), []


def _parse_row(line: str, number: int, shown: str, problems: list[str]) -> tuple[float, float] | None:
    cells = [c.strip() for c in line.split(",")]
    if len(cells) != 2:
        problems.append(f"{shown} line {number}: expected 2 values (pct,wrist_deg), found {len(cells)}")
        return None
    values: list[float] = []
    for column, cell in zip(("pct", "wrist_deg"), cells, strict=True):
        if cell.lower() in _NOT_FINITE:
            problems.append(f"{shown} line {number}: {column} is {cell}; every value must be a finite number")
            return None
        if not _NUMBER_RE.fullmatch(cell):
            problems.append(f"{shown} line {number}: {column} {cell!r} is not a number")
            return None
        value = float(cell)
        if not math.isfinite(value):
            problems.append(f"{shown} line {number}: {column} is {cell}; every value must be a finite number")
            return None
        values.append(value)
    return values[0], values[1]


def _check_pct(pct: list[float], lines: list[int], shown: str, problems: list[str]) -> None:
    if pct[0] != 0.0:
        problems.append(f"{shown} line {lines[0]}: pct starts at {pct[0]:g}; the first row must be pct 0")
    if pct[-1] != 100.0:
        problems.append(f"{shown} line {lines[-1]}: pct ends at {pct[-1]:g}; the last row must be pct 100")
    for i in range(1, len(pct)):
        if pct[i] <= pct[i - 1]:
            problems.append(f"{shown} line {lines[i]}: pct {pct[i]:g} does not increase "
                            f"(previous row: {pct[i - 1]:g}); pct must strictly increase from 0 to 100")
