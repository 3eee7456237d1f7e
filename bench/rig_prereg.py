"""The preregistered rig predictions (tests/sim/test_rig_prereg.py, R1-R7) on any seeds: the same trials
and measures as the test file, for hold-out seeds the file's own parametrization does not run.

    python bench/rig_prereg.py [--seeds 51,52,53] [--bench-seeds 51,52]
    python bench/rig_prereg.py --rig TWIN.yaml --k-c K [--seeds ...]   # on a rig identified by teleop identify
    python bench/rig_prereg.py [--rig TWIN.yaml] --k-c-sweep 0.12,0.15,0.18 --seeds 31   # which k_c walking wants

TELEOP_PREREG_FULL=1 for the paper's 300 s trials (the test file's switch). Compiled build advised.
With --rig (a `backend: sim` rig file with a `sim:` section, e.g. what `teleop identify` writes from a
real rig's benchtop sessions) the walking trials run on that rig's parameters (the default
participant, as the test file's), with the protocols' k_c replaced by --k-c (the value `teleop
identify` prints for that rig); the benchtop rows (R7) then run `teleop run --rig` too.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "sim"))

import app.compiled  # noqa: E402

app.compiled.use_fresh_build()

import numpy as np  # noqa: E402
import test_rig_prereg as rp  # noqa: E402

FILE_TRIALS = rp._walking_tests
"""The test file's own trials (the protocols' k_c)."""


def use_k_c(k_c: float) -> None:
    """From now on the test file's trials run with this k_c of Eq. 1 (its cached errors dropped)."""
    import dataclasses

    def trials(protocol: str) -> list:
        return [dataclasses.replace(t, gains=dataclasses.replace(t.gains, k_c_deg_per_nm=k_c))
                for t in FILE_TRIALS(protocol)]

    rp._walking_tests = trials
    rp.ankle_errors.cache_clear()
    rp.torque_errors.cache_clear()


def on_rig(path: str, k_c: float | None) -> None:
    """Run the test file's trials on the rig file's simulated rig (and k_c): its simulate and its trials,
    wrapped; the predictions and measures are the file's own."""
    import functools

    from app.devices.rig_file import load_rig
    from app.devices.rig_sim import apply_sim_overrides
    from app.devices.sim.params import SimParams

    rig = load_rig(path)
    rp.simulate = functools.partial(rp.simulate, sim_params=apply_sim_overrides(SimParams(), rig))
    if k_c is not None:
        use_k_c(k_c)
    rp.BENCH_RIG = str(Path(path).resolve())
    print(f"rig {rig.name} ({path}): {dict(rig.sim_overrides)}; k_c {k_c if k_c is not None else 'as the protocols'}")


def k_c_sweep(values: list[float], seed: int) -> int:
    """Day-2 testing trial 0 at each k_c: which k_c walking wants, against the one the benchtop gave."""
    for k_c in values:
        use_k_c(k_c)
        before, last = rp.ankle_errors(seed, 0)
        print(f"k_c {k_c:.4f} drum °/N·m: ankle error before learning {before.mean():.3f}°, "
              f"last 30 s {last.mean():.3f}° (seed {seed})", flush=True)
    return 0


def verdict(ok: bool) -> str:
    return "held" if ok else "FAILED"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", default="51,52,53")
    ap.add_argument("--bench-seeds", default="51,52")
    ap.add_argument("--rig", default=None, metavar="RIG.yaml", help="a simulated rig file (backend: sim, sim: section)")
    ap.add_argument("--k-c", type=float, default=None, metavar="DEG_PER_NM",
                    help="k_c of Eq. 1 for that rig (teleop identify prints it); default: the protocols'")
    ap.add_argument("--k-c-sweep", default="", metavar="K1,K2,...",
                    help="instead of R1-R7: day-2 trial 0's ankle error before learning and in the last 30 s "
                         "for each k_c (seed: the first of --seeds)")
    a = ap.parse_args()
    if a.rig:
        on_rig(a.rig, a.k_c)
    if a.k_c_sweep:
        return k_c_sweep([float(k) for k in a.k_c_sweep.split(",")], int(a.seeds.split(",")[0]))
    print(f"hot path: {app.compiled.use_fresh_build()[1]}; trials {rp.DURATION_S:g} s")
    t0 = time.perf_counter()
    n_day2 = len(rp._walking_tests("day2_position_control.yaml"))
    for seed in (int(s) for s in a.seeds.split(",")):
        for i in range(n_day2):
            before, last = rp.ankle_errors(seed, i)
            print(f"seed {seed} day-2 trial {i}: R1 last 30 s {last.mean():.3f}° ({verdict(0.4 <= last.mean() <= 1.6)}), "
                  f"R2 SD {last.std(ddof=1):.3f}° ({verdict(last.std(ddof=1) >= 0.1)}), R3 before {before.mean():.3f}° "
                  f"= {before.mean() / last.mean():.2f}x ({verdict(before.mean() >= 1.3 * last.mean())})", flush=True)
        good, _ = rp.ankle_errors(seed, 0)
        bad, _ = rp.ankle_errors(seed, 0, 0.7)
        diff = bad.mean() - good.mean()
        se = float(np.sqrt(bad.var(ddof=1) / len(bad) + good.var(ddof=1) / len(good)))
        print(f"seed {seed}: R4 k_c 30 % low {diff:+.3f}° (2 SE {2 * se:.3f}°) ({verdict(diff > 0.05 and diff > 2 * se)})")
        day1 = [rp.torque_errors(seed, i) for i in (0, 1)]
        peaks = {traj: peak for _, peak, traj in day1}
        rise = peaks["more_plantarflexion"] / peaks["less_plantarflexion"] - 1.0
        print(f"seed {seed}: R5 torque error {day1[0][0]:.1f} %, {day1[1][0]:.1f} % "
              f"({verdict(all(4.0 <= p <= 17.0 for p, _, _ in day1))}); R6 peak rise {100 * rise:+.1f} % "
              f"({peaks['less_plantarflexion']:.1f} -> {peaks['more_plantarflexion']:.1f} N·m) "
              f"({verdict(0.10 <= rise <= 0.25)})", flush=True)
    for seed in (int(s) for s in a.bench_seeds.split(",") if s):
        g = rp.benchtop("benchtop_ankle_torque_accuracy", seed)["metrics"]["rms_error_nm"]
        w = rp.benchtop("benchtop_wrist_static", seed)["static_accuracy"]
        print(f"bench seed {seed}: R7 gauge {g:.2f} N·m ({verdict(1.2 <= g <= 2.2)}), wrist static "
              f"{w['rms_error']:.4f} N·m R² {w['r_squared']:.4f} "
              f"({verdict(0.02 <= w['rms_error'] <= 0.04 and w['r_squared'] > 0.99)})", flush=True)
    print(f"({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
