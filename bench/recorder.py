"""Benchmark: what the HDF5 recorder adds to the closed loop, and the file it writes.

    python bench/recorder.py [--seconds 300] [--mode position|torque] [--repeat 2] [--speed F]
                             [--config level=1,threads=0,chunk=1000,fsync=0 ...]

Runs the same simulated walking trial back to back without recording (rows built, then dropped) and
with the recorder in each configuration (fsync off unless `fsync=1`), alternating, and
prints per configuration: µs/tick added — CPU of the loop's own thread (`time.thread_time`: what the
1 kHz loop pays), CPU of all threads of this process (`time.process_time`: compression in the pool
included) and wall time —, file size and its size scaled to a 5-minute trial. Timing lives here, never in tests.
The first line says which hot path ran (`TELEOP_PURE_PYTHON=1` times the sources). `--speed F` paces the
loop at F × real time (`--speed 1`: as `teleop run --speed realtime`, the loop sleeping between its
ticks; the CPU then includes the sleeps' wake-ups, the same with and without recording); without it
the loop runs flat out, so the recorder's work and the loop's compete for the caches and (with a pool)
the GIL all the time.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.compiled import use_fresh_build  # noqa: E402

use_fresh_build()

from app.devices.sim.backend import SimBackend  # noqa: E402 - imported before timing (scipy)
from app.recording.recorder import SessionRecorder  # noqa: E402
from app.recording.records import SessionMeta  # noqa: E402
from app.recording.sink import RecorderSink, sensor_packings  # noqa: E402
from app.runtime.dryrun import simulate, walking_spec  # noqa: E402
from app.runtime.memory import NullSink  # noqa: E402


def parse_config(text: str) -> dict[str, int]:
    cfg = {"level": 1, "threads": 0, "chunk": 1000, "fsync": 0}
    for part in filter(None, text.split(",")):
        key, _, value = part.partition("=")
        if key not in cfg:
            raise SystemExit(f"--config: unknown key {key!r} (level, threads, chunk, fsync)")
        cfg[key] = int(value)
    return cfg


def run(spec, sink, speed: float | None = None) -> tuple[float, float, float, int]:
    """(process CPU s, all threads; wall s; CPU s of the loop's own thread; ticks)."""
    from app.runtime.clock import PacedClock

    clock = PacedClock(speed) if speed else None
    c0, w0, l0 = time.process_time(), time.perf_counter(), time.thread_time()
    _, res, _ = simulate(spec, seed=1, sink=sink, clock=clock)
    if isinstance(sink, RecorderSink):
        sink.recorder.close()
    return time.process_time() - c0, time.perf_counter() - w0, time.thread_time() - l0, res.n_ticks


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=300.0, help="simulated seconds of the walking trial")
    ap.add_argument("--mode", choices=("position", "torque"), default="position")
    ap.add_argument("--repeat", type=int, default=2, help="alternating runs of each configuration")
    ap.add_argument("--speed", type=float, default=None, metavar="F",
                    help="pace the loop at F x real time (default: as fast as it goes)")
    ap.add_argument("--config", action="append", default=None,
                    help="recorder configuration, e.g. level=1,threads=0,chunk=1000 (repeatable)")
    args = ap.parse_args()
    configs = [parse_config(c) for c in (args.config or ["level=1,threads=0,chunk=1000"])]
    spec = walking_spec(mode=args.mode, duration_s=args.seconds, ilc_last_s=min(90.0, args.seconds / 2))

    import app.compiled

    print(f"hot path: {app.compiled.STATUS[1]}")
    pace = f"paced at {args.speed:g}x real time" if args.speed else "as fast as it goes"
    print(f"trial: {args.mode} walking, {args.seconds:.0f} s simulated, {pace}, {args.repeat} alternating runs each")
    packings = sensor_packings(SimBackend(seed=1, device=spec.device))  # as `teleop run` stores them
    base_cpu, base_wall, base_loop = [], [], []
    results: dict[int, tuple[list[float], list[float], list[float], int]] = {
        i: ([], [], [], 0) for i in range(len(configs))}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeat):
            cpu, wall, loop, ticks = run(spec, NullSink(), args.speed)
            base_cpu.append(cpu / ticks)
            base_wall.append(wall / ticks)
            base_loop.append(loop / ticks)
            for i, cfg in enumerate(configs):
                out = Path(tmp) / f"{i}-{r}"
                rec = SessionRecorder.create(out, SessionMeta(participant="bench", protocol_name="bench"),
                                             fsync=bool(cfg["fsync"]), gzip_level=cfg["level"], threads=cfg["threads"],
                                             min_block_rows=cfg["chunk"],
                                             max_block_rows=max(16000, cfg["chunk"]))
                cpu, wall, loop, ticks = run(spec, RecorderSink(rec, packings=packings), args.speed)
                cpus, walls, loops, _ = results[i]
                cpus.append(cpu / ticks)
                walls.append(wall / ticks)
                loops.append(loop / ticks)
                results[i] = (cpus, walls, loops, rec.path.stat().st_size)
    b_cpu, b_wall, b_loop = (statistics.median(x) for x in (base_cpu, base_wall, base_loop))
    print(f"closed loop, no recording: {1e6 * b_cpu:6.2f} us/tick CPU, {1e6 * b_wall:6.2f} us/tick wall")
    for i, cfg in enumerate(configs):
        cpus, walls, loops, size = results[i]
        c, w, lp = statistics.median(cpus), statistics.median(walls), statistics.median(loops)
        label = ",".join(f"{k}={v}" for k, v in cfg.items())
        print(f"recording {label:26s}: +{1e6 * (lp - b_loop):5.2f} us/tick CPU of the loop's thread, "
              f"+{1e6 * (c - b_cpu):5.2f} CPU of all threads, +{1e6 * (w - b_wall):5.2f} wall; "
              f"file {size / 1e6:6.2f} MB = {size / 1e6 * 300 / args.seconds:6.2f} MB per 5-min trial")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
