"""Where each side's microseconds go on the lockstep UDP link: per-phase wall and CPU time per tick.

    python bench/udp_phases.py [--seconds 20] [--rig rigs/loopback.yaml]

Runs one position-walking trial (haptics, ILC for the last quarter) with `teleop run --rig` against
`teleop rig serve --lockstep`, each side in its own process, with the phases of the link's tick wrapped
in timers (host: `UdpBackend.read`, `write`; emulator: receiving the command, ending the tick, encoding
and sending the sensor packet, the send itself). Wall and thread CPU (time.thread_time) per tick are
printed per phase; the timers add ~0.5 µs per phase. `bench/udp_link.py --lockstep-day2` is the figure
without them. Run with the compiled hot path (see app/compiled.py) to see what a lab run costs.
"""

from __future__ import annotations

import argparse
import atexit
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

HOST_PHASES = ("read", "write")
EMULATOR_PHASES = ("_wait_lockstep", "_datagram", "_end_tick", "_send_sensor", "_sendto")

PROTOCOL = """name: udp_phases
description: one position walking trial for the link's per-phase timers
blocks:
  - name: walk
    kind: testing
    posture: walking
    mode: position
    haptics: true
    x_axis: gait
    ilc: {{last_s: {ilc_s}}}
    trials:
      - {{name: passive_walking, duration_s: {seconds}, trajectory: passive_walking.csv}}
"""


def _timed(cls: type, names: tuple[str, ...], side: str) -> None:
    """Wrap `names` of `cls` in wall and thread-CPU timers; print the totals per tick at exit (stderr)."""
    acc = {n: [0, 0.0, 0.0] for n in names}
    for name in names:
        f = getattr(cls, name)

        def wrapped(self, *a, _f=f, _r=acc[name], **k):  # noqa: ANN001, ANN002, ANN003, ANN202
            t0, c0 = time.perf_counter(), time.thread_time()
            try:
                return _f(self, *a, **k)
            finally:
                _r[0] += 1
                _r[1] += time.perf_counter() - t0
                _r[2] += time.thread_time() - c0

        setattr(cls, name, wrapped)

    def report() -> None:
        ticks = max(1, acc[names[0]][0])
        print(f"{side}: {ticks} ticks; per tick (nested phases are inside their callers):", file=sys.stderr)
        for n, (calls, wall, cpu) in acc.items():
            print(f"  {n:15s} {calls:7d} calls  wall {1e6 * wall / ticks:6.1f} µs  CPU {1e6 * cpu / ticks:6.1f} µs",
                  file=sys.stderr)

    atexit.register(report)


def child(side: str, argv: list[str]) -> int:
    from app.compiled import use_fresh_build

    use_fresh_build()
    if side == "host":
        from app.devices.udp.backend import UdpBackend

        _timed(UdpBackend, HOST_PHASES, "host")
    else:
        from app.devices.udp.emulator import TargetEmulator

        _timed(TargetEmulator, EMULATOR_PHASES, "emulator")
    from app.cli import main

    return main(argv)


def run(args: argparse.Namespace) -> None:
    tmp = Path(tempfile.mkdtemp())
    me = [sys.executable, str(Path(__file__).resolve())]
    emu = subprocess.Popen([*me, "--child", "emulator", "rig", "serve", "--rig", args.rig, "--port", "0", "--lockstep"],
                           cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        port = int(re.search(r"127\.0\.0\.1:(\d+)", emu.stdout.readline()).group(1))
        rig = tmp / "rig.yaml"
        rig.write_text(Path(args.rig).read_text().replace("target_port: 47011", f"target_port: {port}"))
        proto = tmp / "phases.yaml"
        proto.write_text(PROTOCOL.format(seconds=args.seconds, ilc_s=max(1, int(args.seconds // 4))))
        load0 = os.getloadavg()[0]
        host = subprocess.run([*me, "--child", "host", "run", str(proto), "--rig", str(rig), "--out", str(tmp),
                               "--quiet", "--participant", "bench"], cwd=ROOT, capture_output=True, text=True)
    finally:
        emu.terminate()
        _, emu_err = emu.communicate(timeout=20)
    print(host.stderr.strip())
    print(emu_err.strip())
    from app.compiled import check_build

    print(f"udp_phases: host exit {host.returncode}; {args.seconds:g} simulated s; load {load0:.1f}→"
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; hot path {check_build()[1]}")


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] == "--child":
        raise SystemExit(child(sys.argv[2], sys.argv[3:]))
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seconds", type=float, default=20.0)
    p.add_argument("--rig", default=str(ROOT / "rigs" / "loopback.yaml"))
    run(p.parse_args())


if __name__ == "__main__":
    main()
