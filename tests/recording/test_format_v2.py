"""Format version 2: compressed chunks written once, flags as uint8, fill-only chunks not stored; the
reader reads versions 1 and 2; the documented dataset table is the schema's."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

from app.recording.reader import read_session, read_trial
from app.recording.recorder import SessionRecorder
from app.recording.records import FORMAT_VERSION, SessionMeta, TrialAttrs
from app.recording.schema import COLUMN_OFFSETS, COLUMNS, ROW_LEN, markdown_table

ROOT = Path(__file__).resolve().parents[2]
META = SessionMeta(participant="P01", protocol_name="v2", seed=1)


def trial(mode: str = "position") -> TrialAttrs:
    return TrialAttrs("b", "t", "testing", mode, True, "walking", "gait", "x.csv", 10.0, None, 0)


def rows(n: int) -> list[tuple[float, ...]]:
    """Smooth floats, the position-mode NaN columns, flags from i; the two benchtop columns NaN."""
    out = []
    nan = float("nan")
    for i in range(n):
        r = [i * 0.001 + k for k in range(ROW_LEN)]
        r[0] = i * 0.001
        r[COLUMN_OFFSETS["ankle_torque_desired_nm"]] = nan
        for j in range(3):
            r[COLUMN_OFFSETS["digit_torque_desired_nm"] + j] = nan
        for k, name in enumerate(("heel_strike", "in_stance", "ilc_on", "haptics_on", "safe")):
            r[COLUMN_OFFSETS[name]] = float(i % (k + 2) == 0) if name != "safe" else 0.0
        r[COLUMN_OFFSETS["benchtop_reference"]] = r[COLUMN_OFFSETS["benchtop_measured"]] = nan
        out.append(tuple(r))
    return out


def test_the_documented_dataset_table_is_the_schemas() -> None:
    doc = (ROOT / "docs" / "recording_format.md").read_text()
    table = doc.split("<!-- columns:begin -->\n", 1)[1].split("<!-- columns:end -->", 1)[0]
    assert table == markdown_table()
    check = subprocess.run([sys.executable, "tools/gen_docs.py", "--check"], cwd=ROOT, capture_output=True, text=True)
    assert check.returncode == 0, check.stdout


def test_chunks_are_compressed_flags_are_uint8_and_nan_columns_take_no_chunks(tmp_path: Path) -> None:
    written = rows(2500)
    with SessionRecorder.create(tmp_path, META, fsync=False) as rec:
        tw = rec.begin_trial(trial())
        for r in written:
            tw.append(r)
        tw.end("completed")
    with h5py.File(rec.path, "r") as f:
        assert f.attrs["format_version"] == FORMAT_VERSION == 3
        g = f["trials"][next(iter(f["trials"]))]
        assert g.attrs["chunk_rows"] == 1000
        for col in COLUMNS:
            d = g[col.name]
            assert d.compression == "gzip" and d.chunks[0] == 1000, col.name
            assert d.attrs["description"] == col.description
            assert d.dtype == (np.uint8 if col.kind == "bool" else np.float64)
            assert d.shape[0] == 2500
        for name in ("ankle_torque_desired_nm", "digit_torque_desired_nm", "benchtop_reference", "safe"):
            assert g[name].id.get_num_chunks() == 0, name  # fill value only: nothing stored
            assert (np.isnan(g[name][:]).all() if name != "safe" else not g[name][:].any())
        assert g["wrist_angle_deg"].id.get_num_chunks() == 3  # 1000 + 1000 + the last 500 (padded)
        assert "description" in g["events"].attrs
    data, _ = read_trial(rec.path, read_session(rec.path).trials[0])
    block = np.array(written)
    for col in COLUMNS:
        want = block[:, COLUMN_OFFSETS[col.name]: COLUMN_OFFSETS[col.name] + col.width]
        want = want[:, 0] if col.width == 1 else want
        if col.kind == "bool":
            want = want != 0
        np.testing.assert_array_equal(data[col.name], want, err_msg=col.name)


def test_threads_give_the_same_file_contents(tmp_path: Path) -> None:
    written = rows(3000)
    paths = []
    for threads in (0, 2):
        with SessionRecorder.create(tmp_path / str(threads), META, fsync=False, threads=threads) as rec:
            tw = rec.begin_trial(trial())
            for r in written:
                tw.append(r)
            tw.end("completed")
        paths.append(rec.path)
    a, b = (read_trial(p, read_session(p).trials[0])[0] for p in paths)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name])


def test_a_version_1_file_reads_and_resumes_into_version_2(tmp_path: Path) -> None:
    """Version 1 as it was written: uncompressed float64, flags as the HDF5 enum (bool), 8192-row chunks."""
    path = tmp_path / "v1.h5"
    n = 1500
    block = np.array(rows(n))
    with h5py.File(path, "w", libver=("earliest", "v108")) as f:
        f.attrs.update({**META.root_attrs(), "format_version": 1, "session_status": "completed", "writer": ""})
        g = f.create_group("trials/000_b__t")
        g.attrs.update({**trial().group_attrs(), "status": "completed", "reason": "", "n_rows": n, "n_events": 0,
                        "duration_s": 1.499, "late_ticks": 0, "notes": "", "start_time": META.start_time})
        for col in COLUMNS:
            v = block[:, COLUMN_OFFSETS[col.name]: COLUMN_OFFSETS[col.name] + col.width]
            v = v[:, 0] if col.width == 1 else v
            g.create_dataset(col.name, data=(v != 0) if col.kind == "bool" else v, chunks=(8192, *v.shape[1:]),
                             maxshape=(None, *v.shape[1:]))
        g.create_dataset("events", (0,), maxshape=(None,), chunks=(256,),
                         dtype=[("t_s", "<f8"), ("kind", h5py.string_dtype()), ("detail", h5py.string_dtype())])
    info = read_session(path)
    assert info.format_version == 1 and info.trials[0].n_rows == n
    data, _ = read_trial(path, info.trials[0])
    assert data["heel_strike"].dtype == np.bool_
    np.testing.assert_array_equal(data["heel_strike"], np.arange(n) % 2 == 0)
    np.testing.assert_array_equal(data["time_s"], block[:, 0])

    with SessionRecorder.open_existing(path, fsync=False) as rec:
        tw = rec.begin_trial(trial())
        for r in rows(1200):
            tw.append(r)
        tw.end("completed")
    info = read_session(path)
    assert info.format_version == FORMAT_VERSION and [t.n_rows for t in info.trials] == [n, 1200]
    old, _ = read_trial(path, info.trials[0])
    new, _ = read_trial(path, info.trials[1])
    np.testing.assert_array_equal(old["heel_strike"], np.arange(n) % 2 == 0)
    np.testing.assert_array_equal(new["heel_strike"], np.arange(1200) % 2 == 0)


def test_provenance_at_the_root_and_the_trajectory_in_each_trial(tmp_path: Path) -> None:
    """Plain h5py finds every provenance attribute, the trajectory's contents and a description on
    every dataset (issue 14, item 3)."""
    import platform

    import app
    from app.recording.sink import RecorderSink
    from app.runtime.dryrun import simulate, walking_spec

    rec = SessionRecorder.create(tmp_path, META, fsync=False)
    spec = walking_spec(duration_s=2.0, ilc_last_s=None)
    simulate(spec, seed=1, sink=RecorderSink(rec))
    rec.close()
    with h5py.File(rec.path, "r") as f:
        a = f.attrs
        for name in ("software_version", "software_commit", "software_dirty", "python_version", "numpy_version",
                     "h5py_version", "qt_version", "host", "rig_path", "rig_yaml"):
            assert name in a, name
        assert a["software_version"] == app.__version__ and a["python_version"] == platform.python_version()
        assert a["numpy_version"] == np.__version__ and a["h5py_version"] == h5py.__version__
        commit = str(a["software_commit"])
        assert commit == "unknown" or (len(commit) == 40 and a["software_dirty"] in ("true", "false"))
        g = f["trials"][next(iter(f["trials"]))]
        import json

        traj = json.loads(g.attrs["trajectory_json"])
        assert traj["name"] == "passive_walking.csv"
        assert traj["wrist_deg"] == list(spec.trajectory.wrist_deg) and traj["pct"] == list(spec.trajectory.pct)
        for name, d in g.items():
            assert str(d.attrs["description"]).strip(), name
