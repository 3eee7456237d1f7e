"""Compare two session files dataset by dataset, bit for bit (NaN equal to NaN).

    python tools/compare_sessions.py A.h5 B.h5

For refactors of the hot path: record the same protocol with the same seed before and after
(`teleop run PROTOCOL --backend sim --seed 7 --speed max`) and compare. Exit 0 when every 1 kHz dataset
of every trial group is identical and the events agree (time, kind, detail); exit 1 listing what
differs. Datasets only one file has are listed, not counted as differences (a newer format may add some).
"""

from __future__ import annotations

import sys
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.recording.packing import EXACT_SUFFIX  # noqa: E402
from app.recording.reader import read_column  # noqa: E402


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    if a.shape != b.shape:
        return False
    if a.dtype.kind == "f" or b.dtype.kind == "f":
        a, b = a.astype(float), b.astype(float)
        return bool(((a == b) | (np.isnan(a) & np.isnan(b))).all())
    if a.dtype.names:  # the events table
        return all(_same_field(a[n], b[n]) for n in a.dtype.names)
    return bool((a == b).all())


def _same_field(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and all(x == y or (x != x and y != y) for x, y in zip(a.tolist(), b.tolist(), strict=True))


def compare(path_a: str, path_b: str) -> list[str]:
    problems: list[str] = []
    with h5py.File(path_a, "r") as fa, h5py.File(path_b, "r") as fb:
        ga, gb = fa["trials"], fb["trials"]
        if sorted(ga) != sorted(gb):
            return [f"trial groups differ: {sorted(ga)} vs {sorted(gb)}"]
        for name in sorted(ga):
            a, b = ga[name], gb[name]
            for d in sorted(set(a) | set(b)):
                if d.endswith(EXACT_SUFFIX):
                    continue  # part of its column (read_column)
                if d not in a or d not in b:
                    print(f"note: {name}/{d} only in {'B' if d not in a else 'A'}")
                    continue
                n_a, n_b = int(a.attrs.get("n_rows", a[d].shape[0])), int(b.attrs.get("n_rows", b[d].shape[0]))
                # 1 kHz columns as the reader returns them: packed counts unpacked (format 3)
                x, y = (a[d][()], b[d][()]) if d == "events" else (read_column(a, d, 0, n_a), read_column(b, d, 0, n_b))
                if not _same(x, y):
                    problems.append(f"{name}/{d} differs")
    return problems


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    problems = compare(*argv)
    for p in problems:
        print(p)
    print("identical" if not problems else f"{len(problems)} difference(s)")
    return 0 if not problems else 1


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
