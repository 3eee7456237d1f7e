"""Bytes each trial of a session file takes on disk (what its chunks hold, after compression).

    python tools/trial_sizes.py SESSION.h5

One line per trial group: posture, duration, MB; a dataset with two names (a hard link, format 3) is
counted once. For the size figures of docs/recording_format.md.
"""

from __future__ import annotations

import sys

import h5py


def trial_sizes(path: str) -> list[tuple[str, str, float, int]]:
    """(group name, posture, duration_s, bytes) of every trial group, in name order."""
    out = []
    with h5py.File(path, "r") as f:
        for name in sorted(f["trials"]):
            g = f["trials"][name]
            seen: set[int] = set()
            size = 0
            for v in g.values():
                if isinstance(v, h5py.Dataset) and v.id.__hash__() not in seen:
                    seen.add(v.id.__hash__())
                    size += v.id.get_storage_size()
            out.append((name, str(g.attrs.get("posture", "")), float(g.attrs.get("duration_s", 0.0)), size))
    return out


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    for name, posture, duration_s, size in trial_sizes(argv[0]):
        print(f"{name:50s} {posture:9s} {duration_s:6.0f} s {size / 1e6:7.2f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
