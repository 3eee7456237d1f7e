"""The preregistered participant predictions (tests/sim/test_participant_prereg.py) at full length:
the paper's 5-minute trials, on the development seeds and on hold-out seeds.

    python bench/participant_prereg.py [--seeds 11,12] [--holdout 31,32,33] [--duration 300]
    python bench/participant_prereg.py --why [--seeds 11]      # why P2 fails: skill held, parts removed
    python bench/participant_prereg.py --rates [--seeds 11]    # P2 against the learning rate
    python bench/participant_prereg.py --haptics               # haptics off vs on, w held at 0.6 and 1
    python bench/participant_prereg.py --population --seeds 41,42,43   # drawn participants (teleop run's)

For each seed: the day-1 and day-2 wrist errors with learning and with the learning rate at 0 (the
negative control), each trial's error, and P1/P2/P3 held or failed. The tests run the same sessions
compressed to 60 s trials (their SHORT_S); this script is the full-length record. Development seeds
(11, 12) are the ones the model's authors looked at; hold-out seeds are ones nobody tuned on. Needs
the compiled hot path to take minutes rather than tens of minutes (README: the compiled venv).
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

import dataclasses  # noqa: E402

import numpy as np  # noqa: E402
import test_participant_prereg as prereg  # noqa: E402
from participant_runs import days, haptics_off_on, held_skill  # noqa: E402

from app.devices.sim.params import SimParams  # noqa: E402


def _seeds(text: str) -> list[int]:
    return [int(s) for s in text.split(",") if s.strip()]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="11,12", help="development seeds (default 11,12)")
    ap.add_argument("--holdout", default="31,32,33", help="hold-out seeds (default 31,32,33)")
    ap.add_argument("--duration", type=float, default=prereg.FULL_S, help="trial length, s (default 300)")
    ap.add_argument("--why", action="store_true", help="day 1 vs day 2 with the skill held and parts removed")
    ap.add_argument("--rates", action="store_true", help="day 1 vs day 2 for other learning rates and w0 = 0")
    ap.add_argument("--haptics", action="store_true", help="ankle torque and wrist with haptics off vs on")
    ap.add_argument("--population", action="store_true",
                    help="day 1 vs day 2 of the participants the seeds draw (teleop run --seed N), learning as drawn")
    args = ap.parse_args(argv)
    print(f"hot path: {app.compiled.STATUS[1]}; trials of {args.duration:g} s", file=sys.stderr)
    if args.why or args.rates:
        default = SimParams()
        variants = ({"fully trained (w = 1)": held_skill(1.0),
                     "fully trained, no motor noise": held_skill(1.0, motor_noise_sd_deg=0.0),
                     "fully trained, no noise, no residual lag": held_skill(1.0, motor_noise_sd_deg=0.0,
                                                                            reaction_lag_s=0.0),
                     "naive (w = 0.6 held)": held_skill(0.6)} if args.why else
                    {f"learning rate 1/{n}": dataclasses.replace(default, wrist=dataclasses.replace(
                        default.wrist, ff_learning_rate_per_s=1.0 / n)) for n in (150, 600, 1200)}
                    | {"naive w0 = 0, rate 1/300": dataclasses.replace(default, wrist=dataclasses.replace(
                        default.wrist, ff_initial_skill_fraction=0.0))})
        for seed in _seeds(args.seeds):
            for label, params in variants.items():
                d1, d2 = days(seed, params, args.duration)
                print(f"seed {seed}, {label}: day 1 {np.mean(d1):.2f} deg {np.round(d1, 2).tolist()}, "
                      f"day 2 {np.mean(d2):.2f} deg {np.round(d2, 2).tolist()}", flush=True)
        return 0
    if args.population:
        from app.devices.sim.population import draw_participant

        for seed in _seeds(args.seeds):
            params, drawn = draw_participant(seed)
            d1, d2 = days(seed, params, args.duration)
            print(f"drawn participant {seed} (learning rate 1/{1.0 / drawn['ff_learning_rate_per_s']:.0f} per s, "
                  f"w0 {drawn['ff_initial_skill_fraction']:.2f}, lag {1000 * drawn['reaction_lag_s']:.0f} ms): "
                  f"day 1 {np.mean(d1):.2f} deg, day 2 {np.mean(d2):.2f} deg | P1 "
                  f"{'held' if 1.0 <= np.mean(d2) <= 2.5 else 'FAILED'}, P2 {'held' if np.mean(d1) > np.mean(d2) else 'FAILED'}",
                  flush=True)
        return 0
    if args.haptics:
        for skill in (0.6, 1.0):
            res = haptics_off_on(21, skill, 60.0)
            for key in ("wrist_angle_deg", "ankle_angle_deg", "ankle_torque_nm"):
                off, on = res[False][key].mean(0), res[True][key].mean(0)
                print(f"seed 21, w = {skill}: {key} peak off {off.max():.1f} on {on.max():.1f}; mean profiles "
                      f"differ by {np.sqrt(np.mean((on - off) ** 2)):.2f} RMS; per-cycle SD "
                      f"{res[False][key].std(0).mean():.2f}", flush=True)
        return 0
    for label, seeds in (("development", _seeds(args.seeds)), ("hold-out", _seeds(args.holdout))):
        for seed in seeds:
            t0 = time.monotonic()
            d1, d2 = prereg.two_days(seed, True, args.duration)
            c1, c2 = prereg.two_days(seed, False, args.duration)
            p1 = 1.0 <= d2 <= 2.5
            p2 = d1 > d2
            p3 = abs(c1 - c2) < min(0.3, (d1 - d2) / 3.0)
            print(f"{label} seed {seed}: learning day1 {d1:.2f} day2 {d2:.2f} deg; rate 0 day1 {c1:.2f} "
                  f"day2 {c2:.2f} deg | P1 {'held' if p1 else 'FAILED'}, P2 {'held' if p2 else 'FAILED'}, "
                  f"P3 {'held' if p3 else 'FAILED'} ({time.monotonic() - t0:.0f} s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
