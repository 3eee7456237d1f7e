"""`teleop export`: CSV (one per trial, names and units) and MATLAB files equal to the HDF5 columns."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from scipy.io import loadmat

from app.cli import main
from app.recording.reader import read_session, read_trial
from app.recording.recorder import SessionRecorder
from app.recording.records import SessionMeta, TrialAttrs
from app.recording.schema import COLUMNS
from tests.recording.test_packing import LINKS, PACKINGS, rows


def _session(tmp_path: Path) -> Path:
    written = [list(r) for r in rows(2300)]
    written[5][3] = float("nan")  # a NaN in a computed column
    with SessionRecorder.create(tmp_path, SessionMeta(participant="P01", protocol_name="x", seed=1),
                                fsync=False) as rec:
        for k, name in enumerate(("passive", "active")):
            tw = rec.begin_trial(TrialAttrs("b", name, "testing", "position", True, "walking", "gait", "x.csv",
                                            10.0, None, k), links=LINKS, packings=PACKINGS)
            for r in written[: 2300 - 700 * k]:
                tw.append(tuple(r))
            tw.event(0.5, "heel_strike", "stride estimate 1.100 s")
            tw.end("completed")
    return rec.path


def test_csv_round_trips_every_column_with_names_and_units(tmp_path: Path, capsys) -> None:
    path = _session(tmp_path)
    assert main(["export", str(path), "--to", "csv", "--out", str(tmp_path / "csv")]) == 0
    files = capsys.readouterr().out.split()
    info = read_session(path)
    assert [Path(f).name for f in files] == ["000_b__passive.csv", "000_b__passive.events.csv",
                                             "001_b__active.csv", "001_b__active.events.csv"]
    for trial, name in zip(info.trials, files[::2], strict=True):
        data, events = read_trial(path, trial)
        with open(name, newline="") as fh:
            lines = list(csv.reader(fh))
        header, units, body = lines[0], lines[1], lines[2:]
        assert len(body) == trial.n_rows
        assert header[:2] == ["time_s", "wrist_angle_deg"] and units[:2] == ["s", "deg"]
        assert "digit_angle_deg_heel" in header and units[header.index("digit_torque_nm_toe_medial")] == "N·m"
        table = np.array(body, dtype=object)
        for col in COLUMNS:
            want = data[col.name]
            if col.width == 1:
                got = table[:, header.index(col.name)]
                got = got.astype(int).astype(bool) if want.dtype == np.bool_ else got.astype(float)
            else:
                got = np.stack([table[:, header.index(f"{col.name}_{d}")].astype(float)
                                for d in ("heel", "toe_lateral", "toe_medial")], axis=1)
            assert np.array_equal(got, want, equal_nan=True), col.name
        with open(name.replace(".csv", ".events.csv"), newline="") as fh:
            ev = list(csv.reader(fh))
        assert ev[0] == ["t_s", "kind", "detail"]
        assert [(float(t), k, d) for t, k, d in ev[1:]] == [(e.t_s, e.kind, e.detail) for e in events]


def test_mat_round_trips_every_column_as_matlab_reads_it(tmp_path: Path, capsys) -> None:
    path = _session(tmp_path)
    assert main(["export", str(path), "--to", "mat", "--out", str(tmp_path / "mat")]) == 0
    (out,) = capsys.readouterr().out.split()
    m = loadmat(out, simplify_cells=True)
    assert m["session"]["participant"] == "P01"
    info = read_session(path)
    for trial in info.trials:
        data, events = read_trial(path, trial)
        s = m[f"trial_{trial.number:03d}"]
        assert s["attrs"]["trial"] == trial.trial and s["units"]["wrist_angle_deg"] == "deg"
        for col in COLUMNS:
            got = np.asarray(s[col.name])
            assert got.shape == data[col.name].shape, col.name
            assert np.array_equal(got, data[col.name], equal_nan=True), col.name
            if col.kind == "bool":  # written as MATLAB logical; scipy reads logical back as uint8 0/1
                assert got.dtype == np.uint8 and set(np.unique(got)) <= {0, 1}, col.name
        assert list(np.atleast_1d(s["events_kind"])) == [e.kind for e in events]


@pytest.mark.parametrize("args,words", [(["export", "nope.h5", "--to", "csv"], "no such file"),
                                        (["export", "{path}", "--to", "xls"], "invalid choice")])
def test_export_errors_are_one_line_and_exit_2(tmp_path: Path, capsys, args, words) -> None:
    path = _session(tmp_path)
    args = [a.replace("{path}", str(path)) for a in args]
    try:
        rc = main(args)
    except SystemExit as exc:  # argparse's own exit for a bad choice
        rc = exc.code
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert words in err[-1]
