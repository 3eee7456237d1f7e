"""The seeded controller fuzz of tests/core/fuzz.py at scale: ≥ 10^7 ticks (the test suite runs 10^5).

    PYTHONPATH=. python bench/controller_fuzz.py [--ticks 10000000] [--per-seed 20000] [--seed0 0]

Every limit on every tick (tests/core/fuzz.py); prints the ticks, faults, E-STOPs and the rate.
"""

from __future__ import annotations

import argparse
import time

from app.compiled import use_fresh_build

use_fresh_build()

from tests.core.fuzz import Stats, fuzz  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=10_000_000)
    ap.add_argument("--per-seed", type=int, default=20_000)
    ap.add_argument("--seed0", type=int, default=0)
    a = ap.parse_args()
    stats = Stats()
    t0 = time.perf_counter()
    seed = a.seed0
    while stats.ticks < a.ticks:
        fuzz(seed, min(a.per_seed, a.ticks - stats.ticks), stats)
        seed += 1
    dt = time.perf_counter() - t0
    print(f"{stats.ticks} ticks over {seed - a.seed0} seeds, {stats.faults} faults, {stats.estops} E-STOPs, "
          f"{stats.safe_ticks} safe ticks: every limit held ({dt:.0f} s, {stats.ticks / dt:.0f} ticks/s)")


if __name__ == "__main__":
    main()
