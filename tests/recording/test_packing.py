"""Format version 3: sensor columns stored as the rig's counts and `display_x` stored once (a hard link)
give back, through the reader, the very floats the trial loop produced — including chunks the counts
cannot hold (NaN, off-grid values), which go to the column's `.exact` companion."""

from __future__ import annotations

import math
import random
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.recording.packing import MISSING_COUNT, Packing
from app.recording.reader import read_session, read_signals, read_trial
from app.recording.recorder import RecorderError, SessionRecorder
from app.recording.records import SessionMeta, TrialAttrs
from app.recording.schema import COLUMN_OFFSETS, COLUMNS, ROW_LEN

META = SessionMeta(participant="P01", protocol_name="v3", seed=1)
Q_DEG = 0.18
PACKINGS = {"wrist_angle_deg": Packing(scale_factor=Q_DEG), "digit_angle_deg": Packing(scale_factor=Q_DEG),
            "motor_angle_deg": Packing(scale_factor=360.0 / 8192.0), "digit_torque_nm": Packing(counts_per_unit=20.0)}
LINKS = {"display_x": "gait_phase_pct"}


def attrs() -> TrialAttrs:
    return TrialAttrs("b", "t", "testing", "position", True, "walking", "gait", "x.csv", 10.0, None, 0)


def rows(n: int, seed: int = 5) -> list[tuple[float, ...]]:
    """Encoder values `q·n` and gauge values `n / 20` as a rig makes them (the products and quotients
    computed here, per value, in Python), smooth computed columns, display_x equal to gait_phase_pct."""
    rng = random.Random(seed)
    out = []
    walk = [0] * 10  # the counts move as a sensor's do: a step of at most one count per tick
    for i in range(n):
        walk = [c + rng.choice((-1, 0, 1)) for c in walk]
        r = [math.sin(i * 0.001 + k) * 10.0 + k for k in range(ROW_LEN)]
        r[0] = i * 0.001
        r[COLUMN_OFFSETS["wrist_angle_deg"]] = Q_DEG * walk[0]
        for j in range(3):
            r[COLUMN_OFFSETS["digit_angle_deg"] + j] = Q_DEG * walk[1 + j]
            r[COLUMN_OFFSETS["motor_angle_deg"] + j] = (360.0 / 8192.0) * (walk[4 + j] - 20000)
            r[COLUMN_OFFSETS["digit_torque_nm"] + j] = (walk[7 + j] + 1000) / 20.0
        r[COLUMN_OFFSETS["display_x"]] = r[COLUMN_OFFSETS["gait_phase_pct"]]
        for name in ("heel_strike", "in_stance", "ilc_on", "haptics_on", "safe"):
            r[COLUMN_OFFSETS[name]] = float(i % 3 == 0)
        out.append(tuple(r))
    return out


def expected(written: list[tuple[float, ...]]) -> dict[str, np.ndarray]:
    block = np.array(written)
    out = {}
    for c in COLUMNS:
        v = block[:, COLUMN_OFFSETS[c.name]: COLUMN_OFFSETS[c.name] + c.width]
        out[c.name] = v[:, 0] if c.width == 1 else v
    return out


def record(tmp_path: Path, written: list[tuple[float, ...]], **kw: object) -> Path:
    with SessionRecorder.create(tmp_path, META, fsync=False) as rec:
        tw = rec.begin_trial(attrs(), **kw)  # type: ignore[arg-type]
        for r in written:
            tw.append(r)
        tw.end("completed")
    return rec.path


def assert_identical(got: np.ndarray, want: np.ndarray, name: str) -> None:
    assert got.dtype == np.float64 or got.dtype == np.bool_, name
    w = want if got.dtype == np.float64 else want != 0.0
    assert got.shape == w.shape, name
    # bit for bit: equal values, NaN where NaN, and the same sign of zero
    assert np.array_equal(got, w, equal_nan=True), name
    if got.dtype == np.float64:
        assert np.array_equal(np.signbit(got), np.signbit(w)), name


def test_packed_and_linked_columns_read_back_bit_for_bit_and_take_less_space(tmp_path: Path) -> None:
    written = rows(3500)
    packed = record(tmp_path / "packed", written, links=LINKS, packings=PACKINGS)
    plain = record(tmp_path / "plain", written)
    want = expected(written)
    info = read_session(packed)
    assert info.format_version == 3
    got, _ = read_trial(packed, info.trials[0])
    assert set(got) == {c.name for c in COLUMNS}
    for c in COLUMNS:
        assert_identical(got[c.name], want[c.name], c.name)
    last = read_signals(packed, info.trials[0], ["wrist_angle_deg", "digit_torque_nm"], last_s=1.2)
    np.testing.assert_array_equal(last.signals["digit_torque_nm"], want["digit_torque_nm"][last.start_row:])
    with h5py.File(packed, "r") as f, h5py.File(plain, "r") as p:
        g, h = f["trials/000_b__t"], p["trials/000_b__t"]
        assert g["display_x"] == g["gait_phase_pct"]  # one object, two names
        assert "display_x" in g["gait_phase_pct"].attrs["description"]
        for name, packing in PACKINGS.items():
            d = g[name]
            assert d.dtype == np.int32 and d.attrs["units"] == h[name].attrs["units"]
            # what a reader with only h5py does, from the attributes
            np.testing.assert_array_equal(packing.unpack(d[:]), want[name])
            assert g[name + ".exact"].id.get_num_chunks() == 0  # every chunk was exact
            assert d.id.get_storage_size() < 0.7 * h[name].id.get_storage_size(), name
        size = sum(v.id.get_storage_size() for v in g.values() if isinstance(v, h5py.Dataset))
        plain_size = sum(v.id.get_storage_size() for v in h.values())
        assert size < plain_size - h["display_x"].id.get_storage_size()


def test_chunks_the_counts_cannot_hold_keep_their_floats(tmp_path: Path) -> None:
    written = [list(r) for r in rows(4200)]
    w = COLUMN_OFFSETS["wrist_angle_deg"]
    t = COLUMN_OFFSETS["digit_torque_nm"]
    written[10][w] = float("nan")          # NaN: the missing count, chunk 0 stays packed
    written[1500][w] = 0.1                 # off the 0.18° grid: chunk 1 keeps its floats
    written[2999][t + 2] = 1e12            # beyond int32 counts: chunk 2 keeps its floats
    written[3300][w] = -0.0                # a signed zero: chunk 3 keeps its floats
    rows_ = [tuple(r) for r in written]
    path = record(tmp_path, rows_, links=LINKS, packings=PACKINGS)
    want = expected(rows_)
    got, _ = read_trial(path, read_session(path).trials[0])
    for c in COLUMNS:
        assert_identical(got[c.name], want[c.name], c.name)
    part = read_signals(path, read_session(path).trials[0], ["wrist_angle_deg"], last_s=2.75)
    assert_identical(part.signals["wrist_angle_deg"], want["wrist_angle_deg"][part.start_row:], "last 2.75 s")
    with h5py.File(path, "r") as f:
        g = f["trials/000_b__t"]
        assert g["wrist_angle_deg"][10] == MISSING_COUNT
        offsets = {int(g["wrist_angle_deg.exact"].id.get_chunk_info(i).chunk_offset[0])
                   for i in range(g["wrist_angle_deg.exact"].id.get_num_chunks())}
        assert offsets == {1000, 3000}
        assert g["digit_torque_nm.exact"].id.get_num_chunks() == 1


def test_a_row_that_breaks_a_link_is_refused_with_what_to_do(tmp_path: Path) -> None:
    bad = [list(r) for r in rows(1200)]
    bad[700][COLUMN_OFFSETS["display_x"]] += 1.0
    with SessionRecorder.create(tmp_path, META, fsync=False) as rec:
        tw = rec.begin_trial(attrs(), links=LINKS)
        for r in bad:
            tw.append(tuple(r))
        with pytest.raises(RecorderError, match="display_x is recorded as a link to gait_phase_pct"):
            tw.end("completed")


@pytest.mark.parametrize(("links", "packings"), [({"display_x": "digit_angle_deg"}, {}),
                                                 ({"display_x": "nope"}, {}),
                                                 ({}, {"heel_strike": Packing(scale_factor=1.0)})])
def test_links_and_packings_that_cannot_be_stored_are_refused(tmp_path: Path, links, packings) -> None:
    with SessionRecorder.create(tmp_path, META, fsync=False) as rec, pytest.raises(RecorderError):
        rec.begin_trial(attrs(), links=links, packings=packings)


def test_packing_is_exact_only_when_unpacking_gives_the_same_float() -> None:
    q = Packing(scale_factor=0.18)
    counts, exact = q.pack(np.array([0.18 * n for n in range(-500, 500)]))
    assert exact and counts.tolist() == list(range(-500, 500))
    assert not q.pack(np.array([0.18 * 3, 0.1]))[1]  # 0.1 is not on the 0.18 grid
    g = Packing(counts_per_unit=20.0)
    assert g.pack(np.array([n / 20.0 for n in range(-100, 100)]))[1]
    with pytest.raises(ValueError):
        Packing()


@pytest.mark.parametrize("threads", [1, 2])
def test_chunks_encoded_ahead_by_the_pool_give_the_same_file(tmp_path: Path, threads: int) -> None:
    """With a pool, each whole chunk is converted and compressed as soon as it fills (while rows keep
    coming); the file must hold exactly what the in-thread writer writes, commits at the same rows."""
    written = [list(r) for r in rows(9300)]
    written[2500][COLUMN_OFFSETS["wrist_angle_deg"]] = 0.1  # one `.exact` chunk
    written = [tuple(r) for r in written]
    results = []
    for n_threads in (0, threads):
        with SessionRecorder.create(tmp_path / str(n_threads), META, fsync=False, threads=n_threads,
                                    max_block_rows=4000, write_interval_s=1e9, clock=lambda: 0.0) as rec:
            tw = rec.begin_trial(attrs(), links=LINKS, packings=PACKINGS)
            for r in written:
                tw.append(r)
            blocks = list(tw.block_rows)
            tw.end("completed")
            results.append((rec.path, blocks, tw.chunks_written, tw.chunks_exact))
    (a, blocks_a, written_a, exact_a), (b, blocks_b, written_b, exact_b) = results
    assert blocks_a == blocks_b == [4000, 4000]
    assert (written_a, exact_a) == (written_b, exact_b) and exact_a == 1
    da, _ = read_trial(a, read_session(a).trials[0])
    db, _ = read_trial(b, read_session(b).trials[0])
    want = expected(written)
    for c in COLUMNS:
        assert_identical(db[c.name], want[c.name], c.name)
        assert_identical(db[c.name], da[c.name], c.name)


def test_a_bad_row_is_refused_at_its_append_and_the_rows_around_it_record(tmp_path: Path) -> None:
    """Rows are packed as they come (trial_writer.py), so a bad one is refused at once, by its own
    append, and nothing of it is kept; with a pool encoding ahead, the good rows before and after it
    are all recorded. (Before, it waited in the buffer and failed the whole block at its write.)"""
    rec = SessionRecorder.create(tmp_path, META, fsync=False, threads=1, max_block_rows=4000,
                                 write_interval_s=1e9, clock=lambda: 0.0)
    tw = rec.begin_trial(attrs())
    good = rows(4000)
    for i, r in enumerate(good):
        if i == 1500:
            with pytest.raises(RecorderError, match=f"rows must hold {ROW_LEN} values .*got rows of length .{ROW_LEN - 1}"):
                tw.append(r[:-1])
        tw.append(r)
    tw.end("completed")
    rec.close()
    (trial,) = read_session(rec.path).trials
    assert trial.n_rows == 4000
    got, _ = read_trial(rec.path, trial)
    assert_identical(got["time_s"], expected(good)["time_s"], "time_s")
