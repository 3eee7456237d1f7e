"""Benchmark: the controller alone and the closed loop over a simulated 5-minute walking trial.

    python bench/closed_loop.py [--seconds 300] [--mode position|torque]

Prints per-tick costs and, as its last line, `closed_loop_realtime_factor: <simulated s per second>`
(controller + simulated rig + participant + the trial loop, no recording). Seconds are this process's
CPU seconds (`time.process_time`): on a shared machine that is what "one core" means, and it does not
count the time other processes hold the core. Timing lives here, never in tests. The first line says
whether the compiled hot path ran (app/compiled.py); `TELEOP_PURE_PYTHON=1` times the sources.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.compiled import use_fresh_build  # noqa: E402

use_fresh_build()  # an entry point: compiled hot path when its build matches the sources

from app.core.controller import Controller  # noqa: E402
from app.core.params import Fit  # noqa: E402
from app.devices.sim.backend import SimBackend  # noqa: E402 - imported before the clock starts (scipy)
from app.runtime.dryrun import simulate, walking_spec  # noqa: E402
from app.runtime.memory import NullSink  # noqa: E402


class SensorTap:
    """Wraps a backend to keep every sensor sample (to replay into the controller alone)."""

    def __init__(self, backend) -> None:
        self.backend = backend
        self.samples = []

    def __getattr__(self, name):
        return getattr(self.backend, name)

    def read(self):
        s = self.backend.read()
        self.samples.append(s)
        return s


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=300.0)
    ap.add_argument("--mode", choices=("position", "torque"), default="position")
    args = ap.parse_args()
    spec = walking_spec(mode=args.mode, duration_s=args.seconds, ilc_last_s=min(90.0, args.seconds / 2))

    # closed loop without recording
    t0 = time.process_time()
    _, res, _ = simulate(spec, seed=1, sink=NullSink())
    wall = time.process_time() - t0
    ticks = res.n_ticks

    # controller alone, replaying the sensor stream of a closed-loop run
    from app.runtime.clock import VirtualClock
    from app.runtime.trial import StopRequest, run_trial

    fit = Fit()
    tap = SensorTap(SimBackend(seed=1, device=spec.device, fit=fit))
    tap.open()
    run_trial(0, spec, tap, fit, NullSink(), VirtualClock(), StopRequest())
    ctrl = Controller(spec.device, spec.gains, fit, mode=spec.mode)
    ctrl.set_haptics(True)
    ctrl.start(0.0)
    ctrl.set_ilc(spec.mode == "position")
    step = ctrl.step
    samples = tap.samples
    t1 = time.process_time()
    for s in samples:
        step(s.t_s, s)
    ctrl_wall = time.process_time() - t1
    n_samples = len(samples)
    del tap, samples  # the replay's 300 000 sensor samples are not kept alive while the recorder is timed

    # closed loop with the HDF5 recorder, configured as `teleop run` configures it (app/runtime/headless.py)
    recorded = {}
    try:
        from app import __version__
        from app.recording.recorder import SessionMeta, SessionRecorder
        from app.recording.sink import RecorderSink, sensor_packings
        from app.runtime.session import now_iso

        configs = {"paced (real time)": {"threads": 0},  # 1000-row blocks and chunks, fsync: a crash loses <= 1 s
                   "--speed max": {"threads": 2, "min_block_rows": 16000, "max_block_rows": 16000, "fsync": False}}
        for label, options in configs.items():
            with tempfile.TemporaryDirectory() as tmp:
                meta = SessionMeta(participant="bench", protocol_name="bench", protocol_path="-", protocol_yaml="",
                                   software_version=__version__, start_time=now_iso(), backend="sim", seed=1,
                                   fit_toe_offset_deg=0.0, fit_height_m=fit.height_m, wrist_side="right",
                                   realtime_priority="virtual")
                rec = SessionRecorder.create(tmp, meta, **options)
                packings = sensor_packings(SimBackend(seed=1, device=spec.device))
                t2, l2 = time.process_time(), time.thread_time()
                simulate(spec, seed=1, sink=RecorderSink(rec, packings=packings))
                rec.close()
                recorded[label] = (time.process_time() - t2, time.thread_time() - l2)
    except ImportError as err:  # recorder not available
        print(f"(recording not timed: {err})")

    import app.compiled

    print(f"hot path: {app.compiled.STATUS[1]}")
    print(f"simulated trial: {args.mode} walking, {ticks} ticks ({ticks / 1000:.0f} s)")
    print(f"controller alone:            {1e6 * ctrl_wall / n_samples:6.2f} us/tick")
    print(f"closed loop:                 {1e6 * wall / ticks:6.2f} us/tick  ({wall:.2f} s wall)")
    for label, (rec_cpu, rec_loop) in recorded.items():
        print(f"closed loop + HDF5 recorder, {label}: {1e6 * rec_cpu / ticks:6.2f} us/tick all threads "
              f"(+{1e6 * (rec_cpu - wall) / ticks:.2f}), {1e6 * rec_loop / ticks:6.2f} in the loop's thread "
              f"(+{1e6 * (rec_loop - wall) / ticks:.2f}); {ticks / 1000 / rec_cpu:.0f}x real time")
    print(f"closed_loop_realtime_factor: {ticks / 1000 / wall:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
