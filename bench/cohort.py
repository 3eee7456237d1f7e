"""Benchmark: participants per minute of `teleop cohort` with 1 and 2 local Dask workers.

    python bench/cohort.py [--participants 6] [--protocol tests/fixtures/cohort_day1.yaml] [--repeat 1]

Each worker count runs the same cohort (same seed, so the same participants) into a fresh folder on a
LocalCluster (127.0.0.1, processes, one thread each). Throughput is participants per minute of wall
time from the first task submitted to the last result (the cluster's start-up is printed apart: it is
paid once per command). The last line: `cohort_speedup_2_workers: <x>` (goal ≥ 1.7 on 2 free cores).
Wall time on a shared machine includes the time other processes hold the cores: label the figures.
`--repeat R` runs the 1-worker and 2-worker cohorts R times alternately (less exposed to a load that
drifts) and takes the speed-up from the medians.
`TELEOP_PURE_PYTHON=1` runs the sources in the workers; without it, the compiled hot path when built.
"""

from __future__ import annotations

import argparse
import io
import os
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.compiled import use_fresh_build  # noqa: E402

use_fresh_build()

from app.cohort.run import CohortRequest, run_cohort  # noqa: E402


def measure(protocol: str, participants: int, workers: int) -> tuple[float, float, str, float]:
    """(participants per minute, cluster start-up s, hot path, cores kept busy) of one cohort run;
    cores busy = the workers' CPU seconds (all their threads) / the run's wall seconds."""
    with tempfile.TemporaryDirectory(prefix="bench_cohort_") as out:
        m = run_cohort(CohortRequest((protocol,), participants, 1, (), out, workers), log=io.StringIO())
        bad = [p for p in m["participants"] if p["status"] != "completed"]
        if bad:
            raise SystemExit(f"bench/cohort.py: {len(bad)} participant(s) failed: {bad[0].get('error')}")
        hot = m["participants"][0].get("hot_path", "?")
        cpu_s = sum(float(p.get("cpu_s", 0.0)) for p in m["participants"])
        return participants / (m["run_s"] / 60.0), float(m["cluster_start_s"]), str(hot), cpu_s / m["run_s"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--participants", type=int, default=6)
    ap.add_argument("--protocol", default=str(ROOT / "tests" / "fixtures" / "cohort_day1.yaml"))
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    print(f"cores: {os.cpu_count()}; load average {os.getloadavg()[0]:.2f} (1 min) at the start")
    rates: dict[int, list[float]] = {1: [], 2: []}
    for _ in range(max(1, args.repeat)):
        for w in (1, 2):
            rate, start_s, hot, busy = measure(args.protocol, args.participants, w)
            rates[w].append(rate)
            print(f"{w} worker(s): {rate:.1f} participants/min ({args.participants} participants of "
                  f"{Path(args.protocol).name}; {busy:.2f} cores busy; cluster start {start_s:.1f} s; "
                  f"workers' hot path: {hot}; load average {os.getloadavg()[0]:.2f})", flush=True)
    one, two = statistics.median(rates[1]), statistics.median(rates[2])
    print(f"median: 1 worker {one:.1f}/min, 2 workers {two:.1f}/min")
    print(f"cohort_speedup_2_workers: {two / one:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
