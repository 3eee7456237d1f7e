"""The README's recording figures, as two-sided bands on the dry run of day 2 (seed 3): the session
file's size and each 5-minute trial's stored size (README, "Recordings", format 3: 178 MB; walking
16.4–18.5 MB, seated or standing 10.2–15.3 MB). A format change that makes the file much bigger fails, and so does
one that makes it suspiciously smaller (a column no longer stored, rows lost)."""

from __future__ import annotations

from pathlib import Path

import h5py

MB = 1e6
MARGIN = 0.10
"""±10 % around the README's range: the spread seen between seeds is inside it."""
FILE_MB = 178.0
TRIAL_MB = {"walking": (16.4, 18.5), "seated": (10.2, 15.3), "standing": (10.2, 15.3)}


def _stored_bytes(g: h5py.Group) -> int:
    """What a trial group's datasets occupy in the file (compressed chunks), events included."""
    total = 0

    def add(_name, obj) -> None:
        nonlocal total
        if isinstance(obj, h5py.Dataset):
            total += obj.id.get_storage_size()

    g.visititems(add)
    return total


def _band(lo: float, hi: float) -> tuple[float, float]:
    return lo * (1 - MARGIN), hi * (1 + MARGIN)


def test_day2_file_and_trial_sizes_are_the_readmes(sessions):
    rc, stdout, stderr, _ = sessions["day2_position_control"]
    assert rc == 0, stderr[-2000:]
    path = Path(stdout.strip().splitlines()[-1])
    lo, hi = _band(FILE_MB, FILE_MB)
    assert lo <= path.stat().st_size / MB <= hi, f"{path.stat().st_size / MB:.1f} MB, README: {FILE_MB} MB"
    with h5py.File(path, "r") as f:
        sizes = []
        for name in sorted(f["trials"]):
            g = f["trials"][name]
            if float(g.attrs["duration_s"]) != 300.0:
                continue
            posture = str(g.attrs["posture"])
            mb = _stored_bytes(g) / MB
            lo, hi = _band(*TRIAL_MB[posture])
            assert lo <= mb <= hi, f"{name} ({posture}): {mb:.1f} MB, README {TRIAL_MB[posture]} MB"
            assert int(g.attrs["n_rows"]) == 300_000  # a 5-minute trial: exactly 300 000 rows, each stored
            sizes.append(posture)
    assert "walking" in sizes and len(sizes) >= 10
