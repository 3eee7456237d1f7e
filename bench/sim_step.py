"""Benchmark: the simulated rig's per-tick cost, read + show_target + write, per posture.

    python bench/sim_step.py [--ticks 20000] [--repeats 7]

Commands and targets are precomputed from a run of the same rig (normative drum angles with the cable
stretch compensation while walking, a slow sine otherwise; a moving wrist target and a small wrist
torque), then replayed into a fresh rig of the same seed while timed, so the timed loop holds only the
three calls the trial loop makes. The per-tick figure is thread CPU time (`time.thread_time`), and
sums over chunks of the run each chunk's fastest repeat: this machine is shared and noisy. Prints one line per posture, the last one `sim_walking_us_per_tick: <µs>`.
Timing lives here, never in tests.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.compiled import use_fresh_build  # noqa: E402

use_fresh_build()  # an entry point: compiled hot path when its build matches the sources

from app.core.kinematics import ankle_to_digits  # noqa: E402
from app.core.samples import RigCommand  # noqa: E402
from app.devices.sim.backend import SimBackend  # noqa: E402
from app.devices.sim.normative import ANKLE_ANGLE_DEG, interp_pct  # noqa: E402

NAN = math.nan
POSTURES = ("walking", "standing", "seated", "benchtop")


def _command(t_s: float, motor_deg: tuple[float, float, float], wrist_nm: float) -> RigCommand:
    return RigCommand(wrist_nm, motor_deg)


def _script(posture: str, ticks: int, seed: int) -> tuple[list[RigCommand], list[float]]:
    """Commands and targets of a plausible trial, from a run that reads the rig's truth."""
    sim = SimBackend(seed=seed)
    sim.open()
    sim.set_condition(posture, "position")
    d0 = sim.calibration_digit_deg
    r = sim.device.drum_per_digit
    kc = sim.nominal_k_c_deg_per_nm
    cmds: list[RigCommand] = []
    targets: list[float] = []
    for _ in range(ticks):
        s = sim.read()
        t = s.t_s
        ph = sim.truth.gait_phase_pct
        ankle = interp_pct(ANKLE_ANGLE_DEG, ph) if ph == ph else 5.0 * math.sin(2.0 * math.pi * 0.5 * t)
        digits = ankle_to_digits(ankle, sim.fit, sim.device)
        motor = tuple((digits[i] - d0[i]) * r + kc * max(s.digit_torque_nm[i], 0.0) for i in range(3))
        c = _command(t, motor, 0.3 * math.sin(2.0 * math.pi * 0.9 * t))  # type: ignore[arg-type]
        target = 2.0 * ankle
        sim.show_target(target)
        sim.write(c)
        cmds.append(c)
        targets.append(target)
    return cmds, targets


def _time_posture(posture: str, ticks: int, repeats: int, seed: int, chunk: int) -> dict[str, float]:
    """Per-tick seconds: the sum over chunks of `chunk` ticks of each chunk's fastest repeat (a burst of
    another process's load spoils one chunk of one repeat, not the figure), divided by the ticks."""
    cmds, targets = _script(posture, ticks, seed)
    chunks = [list(zip(cmds[i:i + chunk], targets[i:i + chunk], strict=True)) for i in range(0, ticks, chunk)]
    clock = time.perf_counter
    cpu = time.thread_time  # this thread's CPU time: the time other processes take the core is not ours
    best_tick = [math.inf] * len(chunks)
    best_split = [[math.inf] * 3 for _ in chunks]
    for _ in range(repeats):
        sim = SimBackend(seed=seed)
        sim.open()
        sim.set_condition(posture, "position")
        read, show, write = sim.read, sim.show_target, sim.write
        for j, pairs in enumerate(chunks):
            t0 = cpu()
            for c, target in pairs:
                read()
                show(target)
                write(c)
            best_tick[j] = min(best_tick[j], cpu() - t0)
        # each call alone, on a second rig driven by the same script (includes the clock's own cost)
        sim = SimBackend(seed=seed)
        sim.open()
        sim.set_condition(posture, "position")
        read, show, write = sim.read, sim.show_target, sim.write
        for j, pairs in enumerate(chunks):
            t_read = t_show = t_write = 0.0
            for c, target in pairs:
                a = clock()
                read()
                b = clock()
                show(target)
                d = clock()
                write(c)
                e = clock()
                t_read += b - a
                t_show += d - b
                t_write += e - d
            bs = best_split[j]
            bs[0] = min(bs[0], t_read)
            bs[1] = min(bs[1], t_show)
            bs[2] = min(bs[2], t_write)
    return {"tick": sum(best_tick) / ticks, "read": sum(b[0] for b in best_split) / ticks,
            "show_target": sum(b[1] for b in best_split) / ticks, "write": sum(b[2] for b in best_split) / ticks}


def _clock_overhead_s(n: int = 200000) -> float:
    clock = time.perf_counter
    best = math.inf
    for _ in range(5):
        t0 = clock()
        for _ in range(n):
            clock()
        best = min(best, (clock() - t0) / n)
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=20000, help="ticks per repeat (20 s of simulated time)")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--chunk", type=int, default=500, help="ticks per timed chunk")
    ap.add_argument("--postures", nargs="+", choices=POSTURES, default=list(POSTURES))
    args = ap.parse_args()
    oh = _clock_overhead_s()
    print(f"python {sys.version.split()[0]}; {args.ticks} ticks x {args.repeats} repeats, per {args.chunk}-tick chunk "
          f"the fastest repeat; split = each call timed alone, perf_counter overhead {oh * 1e6:.3f} us subtracted")
    results = {}
    for posture in args.postures:
        b = _time_posture(posture, args.ticks, args.repeats, args.seed, args.chunk)
        results[posture] = b
        print(f"{posture:9s} {b['tick'] * 1e6:6.2f} us/tick   (read {(b['read'] - oh) * 1e6:5.2f}, "
              f"show_target {(b['show_target'] - oh) * 1e6:5.2f}, write {(b['write'] - oh) * 1e6:5.2f})")
    if "walking" in results:
        print(f"sim_walking_us_per_tick: {results['walking']['tick'] * 1e6:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
