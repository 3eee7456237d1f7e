"""The hardware link on loopback: 60 s free-running against the target emulator (`teleop rig serve`).

    python bench/udp_link.py [--seconds 60] [--rig rigs/loopback.yaml] [--lockstep-day2 [--only BLOCK[/TRIAL]]]

The emulator runs in its own process at 1 kHz; this process runs the trial loop (a seated sine in
position control) with the control process's real-time settings (SCHED_FIFO and a pinned core where
allowed: `apply_realtime_priority`; the result is printed). Reported: the target-measured round trip
(SENSOR sent → the COMMAND acking it received) p50/p99/p99.9/max, and the share of ticks whose command
arrived within the tick (1 − cmd_missed/ticks). Goal (issue 11): ≥ 99.99 % in time, p99.9 ≤ 0.5 ms.

`--lockstep-day2` instead times `teleop run protocols/day2_position_control.yaml` against a lockstep
emulator (the goal: ≥ 10× real time); `--only` times one block or trial of it (as `teleop run --only`),
and the CPU seconds of each side are printed too (per tick: what a quiet machine would take).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.compiled import use_fresh_build  # noqa: E402

use_fresh_build()  # an entry point: compiled hot path when its build matches the sources


def start_emulator(rig: Path, *args: str) -> tuple[subprocess.Popen, Path]:
    proc = subprocess.Popen([sys.executable, "-m", "app", "rig", "serve", "--rig", str(rig), "--port", "0", *args],
                            cwd=ROOT, stdout=subprocess.PIPE, text=True)
    first = proc.stdout.readline()
    port = int(re.search(r"127\.0\.0\.1:(\d+)", first).group(1))
    tmp = Path(tempfile.mkdtemp()) / "rig.yaml"
    tmp.write_text(rig.read_text().replace("target_port: 47011", f"target_port: {port}"))
    return proc, tmp


def free_run(args: argparse.Namespace) -> None:
    from app.devices.rig_file import load_rig
    from app.devices.udp.backend import UdpBackend
    from app.protocol.loader import load_plan
    from app.runtime.clock import VirtualClock
    from app.runtime.control.realtime import apply_realtime_priority
    from app.runtime.stream import Fanout
    from app.runtime.trial import StopRequest, run_trial

    proc, rig_path = start_emulator(Path(args.rig))
    try:
        prio = apply_realtime_priority()
        proto = Path(tempfile.mkdtemp()) / "bench.yaml"
        proto.write_text(f"""name: udp_link_bench
description: a seated sine for the link benchmark
blocks:
  - name: seated
    kind: training
    posture: seated
    mode: position
    trials:
      - {{name: sine, duration_s: {args.seconds}, trajectory: {{sine: {{amplitude_deg: 15, frequency_hz: 0.5, window_s: 4}}}}}}
""")
        plan = load_plan(proto)
        rig = load_rig(rig_path)
        b = UdpBackend(rig)
        b.open()
        t0 = time.perf_counter()
        res = run_trial(0, plan.trials[0], b, plan_fit(), Fanout([]), VirtualClock(), StopRequest())
        wall = time.perf_counter() - t0
        s = b.link_stats()
        b.close()
        ticks = res.n_ticks
        in_time = 1.0 - s["link_commands_missed"] / ticks
        print(f"udp_link: {res.status} {ticks} ticks in {wall:.1f} s wall; real-time settings: {prio}"
              + (f"; reason: {res.reason}" if res.reason else ""))
        print(f"  round trip (target-measured): p50 {s['link_rtt_p50_ms']:.3f} ms, p99 {s['link_rtt_p99_ms']:.3f} ms, "
              f"p99.9 {s['link_rtt_p999_ms']:.3f} ms, max {s['link_rtt_max_ms']:.3f} ms (10 µs bins)")
        print(f"  commands in time: {100 * in_time:.3f} % ({s['link_commands_missed']:.0f} missed); sensor packets "
              f"lost {s['link_packets_lost']:.0f}, late {s['link_packets_late']:.0f}, stale ticks "
              f"{s['link_stale_ticks']:.0f}")
        print(f"  goal: >= 99.99 % in time, p99.9 <= 0.5 ms: "
              f"{'met' if in_time >= 0.9999 and s['link_rtt_p999_ms'] <= 0.5 else 'NOT met'} (cores: {os.cpu_count()}, "
              f"load {os.getloadavg()[0]:.1f})")
    finally:
        proc.terminate()
        proc.wait(10)


def plan_fit():
    from app.core.params import Fit

    return Fit()


def lockstep_day2(args: argparse.Namespace) -> None:
    proc, rig_path = start_emulator(Path(args.rig), "--lockstep")
    day2 = ROOT / "protocols" / "day2_position_control.yaml"
    try:
        out = tempfile.mkdtemp()
        load0 = os.getloadavg()[0]
        t0, c0 = time.perf_counter(), os.times()
        rc = subprocess.call([sys.executable, "-m", "app", "run", str(day2), "--rig", str(rig_path), "--out", out,
                              "--quiet", "--participant", "bench", *(["--only", args.only] if args.only else [])],
                             cwd=ROOT)
        wall = time.perf_counter() - t0
        host_cpu = (os.times().children_user - c0.children_user) + (os.times().children_system - c0.children_system)
        emu_cpu = _cpu_s(proc.pid)
        from app.protocol.loader import load_plan
        from app.runtime.session import select_trials

        plan = load_plan(day2)
        sim_s = sum(plan.trials[i].duration_s for i in select_trials(plan, args.only))
        ticks = sim_s * 1000
        print(f"udp_link --lockstep-day2{' --only ' + args.only if args.only else ''}: exit {rc}; {sim_s:.0f} "
              f"simulated s in {wall:.1f} s wall = {sim_s / wall:.1f}x real time (goal >= 10x; load "
              f"{load0:.1f}→{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores); CPU host {host_cpu:.1f} s "
              f"({1e6 * host_cpu / ticks:.0f} µs/tick), emulator {emu_cpu:.1f} s ({1e6 * emu_cpu / ticks:.0f} µs/tick); "
              f"hot path {__import__('app.compiled').compiled.STATUS[1]}")
    finally:
        proc.terminate()
        proc.wait(10)


def _cpu_s(pid: int) -> float:
    """User + system CPU seconds of a running process (Linux /proc), NaN elsewhere."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return float("nan")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seconds", type=float, default=60.0)
    p.add_argument("--rig", default=str(ROOT / "rigs" / "loopback.yaml"))
    p.add_argument("--lockstep-day2", action="store_true")
    p.add_argument("--only", default=None, metavar="BLOCK[/TRIAL]", help="with --lockstep-day2: one block or trial")
    args = p.parse_args()
    lockstep_day2(args) if args.lockstep_day2 else free_run(args)


if __name__ == "__main__":
    main()
