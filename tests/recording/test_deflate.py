"""The chunks' deflate encoder (app/recording/deflate.py): whichever encoder writes them, HDF5's own
deflate filter (through plain h5py) reads the values back bit for bit, and the file says which wrote it."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.recording import deflate
from app.recording.packing import Packing
from app.recording.schema import COLUMN_OFFSETS
from tests.recording.test_packing import LINKS, PACKINGS, expected, record, rows

ENCODERS = ["zlib", pytest.param("isal", marks=pytest.mark.skipif(deflate._isal is None, reason="isal not installed"))]


@pytest.fixture(params=ENCODERS)
def encoder(request, monkeypatch) -> str:
    if request.param == "zlib":
        monkeypatch.setattr(deflate, "_isal", None)
    return request.param


def test_the_encoder_writes_a_zlib_stream_of_the_same_bytes(encoder: str) -> None:
    data = np.cumsum(np.random.default_rng(3).normal(size=5000)).view(np.uint8)
    for level in (1, 4, 9):
        out = deflate.encoder(level)(memoryview(data))
        assert zlib.decompress(out) == data.tobytes()
        assert out[:1] == b"\x78"  # a zlib header: what HDF5's deflate filter inflates
    assert deflate.encoder(0)(memoryview(data)) == data.tobytes()
    assert encoder.lower()[:4] in deflate.encoder_name(1).lower()


def test_plain_h5py_reads_back_what_either_encoder_wrote(tmp_path: Path, encoder: str) -> None:
    written = rows(2500)
    path = record(tmp_path, written, links=LINKS, packings=PACKINGS)
    want = expected(written)
    with h5py.File(path, "r") as f:
        assert encoder.lower()[:4] in str(f.attrs["deflate_encoder"]).lower()
        g = f["trials/000_b__t"]
        d = g["ankle_angle_deg"]
        assert d.compression == "gzip" and d.shuffle
        np.testing.assert_array_equal(d[:], want["ankle_angle_deg"])  # HDF5's filter pipeline, not ours
        _, raw = d.id.read_direct_chunk((0,))
        shuffled = np.ascontiguousarray(want["ankle_angle_deg"][:1000]).view(np.uint8).reshape(-1, 8).T.tobytes()
        assert zlib.decompress(raw) == shuffled


def test_a_nan_with_another_payload_comes_back_bit_for_bit(tmp_path: Path) -> None:
    """A NaN the rig made with another payload (or sign) is not the missing count's NaN: its chunk keeps
    its float64 values, so the reader returns the very bits that were recorded."""
    odd_nan = struct.unpack("<d", struct.pack("<Q", 0x7FF8_0000_0000_0ABC))[0]
    written = [list(r) for r in rows(2200)]
    w = COLUMN_OFFSETS["wrist_angle_deg"]
    written[1200][w] = odd_nan
    written[100][w] = float("nan")  # the canonical NaN: the missing count, chunk 0 stays packed
    path = record(tmp_path, [tuple(r) for r in written], links=LINKS, packings=PACKINGS)
    from app.recording.reader import read_session, read_trial

    got, _ = read_trial(path, read_session(path).trials[0])
    bits = got["wrist_angle_deg"].view(np.uint64)
    assert int(bits[1200]) == 0x7FF8_0000_0000_0ABC
    assert np.isnan(got["wrist_angle_deg"][100])
    with h5py.File(path, "r") as f:
        exact = f["trials/000_b__t/wrist_angle_deg.exact"]
        assert {int(exact.id.get_chunk_info(i).chunk_offset[0]) for i in range(exact.id.get_num_chunks())} == {1000}


def test_packing_per_chunk_says_which_chunks_are_exact() -> None:
    q = Packing(scale_factor=0.18)
    v = np.array([0.18 * n for n in range(3000)])
    v[1500] = 0.1  # off the grid
    counts, exact = q.pack_chunks(v, 1000)
    assert exact.tolist() == [True, False, True]
    assert counts[:1000].tolist() == list(range(1000))
    _, exact = q.pack_chunks(np.array([0.0, -0.0]), 1)
    assert exact.tolist() == [True, False]  # a signed zero is not the count 0's +0.0


def test_packing_an_empty_column_is_exact() -> None:
    """A trial's first block may hold no rows of a column (e.g. an empty trial end): nothing to refuse."""
    q = Packing(scale_factor=0.18)
    for empty in (np.array([]), np.zeros((0, 3))):
        counts, exact = q.pack(empty)
        assert counts.shape == empty.shape and exact


@pytest.mark.parametrize("shuffle", [True, False])
def test_block_chunks_are_the_bytes_hdf5s_own_filters_store(tmp_path: Path, shuffle: bool) -> None:
    """The writer shuffles a whole block's columns in a few numpy operations (block_chunks.py): every
    chunk's bytes must be what HDF5's own shuffle filter stores for that column (read back raw with
    `read_direct_chunk` from datasets written the ordinary way), fill-only chunks included or not."""
    from types import SimpleNamespace

    from app.recording.block_chunks import BlockChunks
    from app.recording.schema import COLUMNS

    block = np.array(rows(2500))  # 2.5 chunks: the last one padded
    block[:, COLUMN_OFFSETS["ankle_torque_nm"]] = np.nan  # a column of fill values only: no chunk written
    block[1000:2000, COLUMN_OFFSETS["heel_strike"]] = 0.0  # a flag chunk of zeros only
    packed = {"digit_torque_nm": PACKINGS["digit_torque_nm"], "wrist_angle_deg": PACKINGS["wrist_angle_deg"]}
    cols = [SimpleNamespace(dsid=c.name, lo=COLUMN_OFFSETS[c.name], width=c.width, flag=c.kind == "bool",
                            packing=packed.get(c.name), exact_dsid=c.name + ".exact") for c in COLUMNS]
    got = {(d, r0): raw for d, r0, _, raw, _ in BlockChunks(cols, 1000, shuffle).chunks(block, 0)}
    assert len(got) == 3 * len(cols)  # every column's three chunks (the packed ones are exact)
    with h5py.File(tmp_path / "oracle.h5", "w") as f:
        for col in cols:
            v = block[:, col.lo : col.lo + col.width]
            v = v[:, 0] if col.width == 1 else v
            if col.flag:
                v, fill = (v != 0).astype(np.uint8), 0
            elif col.packing is not None:
                v, fill = col.packing.pack(v)[0], 0
            else:
                fill = np.nan
            d = f.create_dataset(col.dsid, shape=(3000, *v.shape[1:]), chunks=(1000, *v.shape[1:]), dtype=v.dtype,
                                 fillvalue=fill, compression="gzip", shuffle=shuffle and v.dtype.itemsize > 1)
            d[:2500] = v
            # past the last row: NaN (a packed column's count of NaN), 0 for flags; written, so that
            # HDF5 stores the padded chunk too
            d[2500:] = col.packing.pack(np.full(1, np.nan))[0][0] if col.packing is not None else fill
            for k in range(3):
                raw = got[(col.dsid, 1000 * k)]
                stored = zlib.decompress(d.id.read_direct_chunk((1000 * k,) + (0,) * (v.ndim - 1))[1])
                is_fill = (np.isnan(d[1000 * k : 1000 * (k + 1)]).all() if col.packing is None and not col.flag
                           else not d[1000 * k : 1000 * (k + 1)].any())
                assert (raw is None) == bool(is_fill), (col.dsid, k)
                if raw is not None:
                    assert raw.tobytes() == stored, (col.dsid, k)
