"""`teleop export SESSION.h5 --to csv|mat [--out DIR]`: a session's trials for tools that do not read HDF5.

- `csv`: one file per trial group, `<group>.csv` (e.g. `004_pos_testing_walking__passive_walking.csv`):
  line 1 the column names, line 2 their units, then one line per committed 1 kHz row (time order).
  A per-digit dataset becomes three columns `<name>_heel`, `<name>_toe_lateral`, `<name>_toe_medial`;
  flags are 0/1; floats are written with 17 significant digits (they read back as the same float64);
  NaN is `NaN`. MATLAB: `readtable(f, "VariableUnitsLine", 2)`; pandas: `read_csv(f, skiprows=[1])`;
  R: `read.csv(f)[-1, ]`. The trial's events go to `<group>.events.csv` (t_s, kind, detail).
- `mat`: one MATLAB file `<session>.mat` (`scipy.io.savemat`, format 5): a struct `session` (the root
  attributes) and one struct per trial, `trial_NNN`, holding every dataset under its own name (N×1 or
  N×3; flags as `logical`), `units` (a struct of strings), `attrs` (the group's attributes) and
  `events_t_s`, `events_kind`, `events_detail`.

Values are those `app.recording.reader` returns (packed sensor columns unpacked, only committed rows).
"""

from __future__ import annotations

import csv
import os
import sys
from pathlib import Path

import h5py
import numpy as np

from app.recording.reader import SessionFileError, read_events, read_session, read_trial

DIGITS = ("heel", "toe_lateral", "toe_medial")
"""Suffixes of the three columns of a per-digit dataset, in its column order."""
FORMATS = ("csv", "mat")


def _units(path: str | os.PathLike[str], group: str) -> dict[str, str]:
    with h5py.File(path, "r", locking=False) as f:
        g = f[group]
        return {name: _text(d.attrs.get("units", "")) for name, d in g.items() if isinstance(d, h5py.Dataset)}


def _text(value: object) -> str:
    return value.decode("utf-8", "replace") if isinstance(value, bytes) else str(value)


def csv_columns(data: dict[str, np.ndarray], units: dict[str, str]) -> list[tuple[str, str, np.ndarray]]:
    """(column name, units, (N,) values) of a trial's datasets, per-digit datasets split in three."""
    out = []
    for name, values in data.items():
        if values.ndim == 2:
            out += [(f"{name}_{d}", units.get(name, ""), values[:, j]) for j, d in enumerate(DIGITS)]
        else:
            out.append((name, units.get(name, ""), values))
    return out


def _cell(values: np.ndarray) -> list[str]:
    if values.dtype == np.bool_:
        return ["1" if v else "0" for v in values.tolist()]
    return ["NaN" if v != v else f"{v:.17g}" for v in values.tolist()]


def export_csv(path: str | os.PathLike[str], out_dir: Path, progress=None) -> list[Path]:
    """One CSV (and one events CSV) per trial group; returns the files written."""
    info = read_session(path)
    written = []
    for i, trial in enumerate(info.trials):
        name = trial.group.rsplit("/", 1)[-1]
        data, events = read_trial(path, trial)
        cols = csv_columns(data, _units(path, trial.group))
        target = out_dir / f"{name}.csv"
        with target.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([c[0] for c in cols])
            w.writerow([c[1] for c in cols])
            w.writerows(zip(*(_cell(c[2]) for c in cols), strict=True))
        ev_path = out_dir / f"{name}.events.csv"
        with ev_path.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["t_s", "kind", "detail"])
            w.writerows((f"{e.t_s:.17g}", e.kind, e.detail) for e in events)
        written += [target, ev_path]
        if progress is not None:
            progress(f"{i + 1}/{len(info.trials)} {target.name}: {trial.n_rows} rows")
    return written


def _mat_value(value: object) -> object:
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.generic):
        return value.item()
    return value


def export_mat(path: str | os.PathLike[str], out_dir: Path, progress=None) -> list[Path]:
    """One `.mat` file for the session; returns it."""
    from scipy.io import savemat

    info = read_session(path)
    content: dict[str, object] = {"session": {k: _mat_value(v) for k, v in info.attrs.items() if v is not None}}
    for i, trial in enumerate(info.trials):
        data, _ = read_trial(path, trial)
        events = read_events(path, trial)
        units = _units(path, trial.group)
        with h5py.File(path, "r", locking=False) as f:
            attrs = {k: _mat_value(v) for k, v in f[trial.group].attrs.items()}
        struct: dict[str, object] = {name: values.reshape(-1, 1) if values.ndim == 1 else values
                                     for name, values in data.items()}
        struct["units"] = {name: units.get(name, "") for name in data}
        struct["attrs"] = attrs
        struct["events_t_s"] = np.array([e.t_s for e in events], dtype=float).reshape(-1, 1)
        struct["events_kind"] = np.array([e.kind for e in events], dtype=object).reshape(-1, 1)
        struct["events_detail"] = np.array([e.detail for e in events], dtype=object).reshape(-1, 1)
        content[f"trial_{max(trial.number, 0):03d}"] = struct
        if progress is not None:
            progress(f"{i + 1}/{len(info.trials)} trial_{max(trial.number, 0):03d} ({trial.key}): {trial.n_rows} rows")
    target = out_dir / f"{Path(path).stem}.mat"
    savemat(target, content, long_field_names=True, do_compression=True, oned_as="column")
    return [target]


def export_command(session: str, to: str, out: str | None) -> int:
    """`teleop export`: exit 0 and the files written (one a line), or exit 2 with one line."""
    if to not in FORMATS:
        print(f"teleop export: error: --to {to!r}: use one of {', '.join(FORMATS)}", file=sys.stderr)
        return 2
    out_dir = Path(out) if out else Path(session).resolve().parent / f"{Path(session).stem}_{to}"
    try:
        read_session(session)
        out_dir.mkdir(parents=True, exist_ok=True)
        export = export_csv if to == "csv" else export_mat
        files = export(session, out_dir, progress=lambda line: print(line, file=sys.stderr))
    except SessionFileError as err:
        print(f"teleop export: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        where = err.filename or out_dir
        print(f"teleop export: error: {where}: {err.strerror or err}; choose another --out", file=sys.stderr)
        return 2
    for p in files:
        print(p)
    return 0


__all__ = ["DIGITS", "FORMATS", "csv_columns", "export_command", "export_csv", "export_mat"]
