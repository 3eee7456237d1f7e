"""The preregistered participant predictions (tests/sim/test_participant_prereg.py) at full length:
the paper's 5-minute trials, on the development seeds and on hold-out seeds.

    python bench/participant_prereg.py [--seeds 11,12] [--holdout 31,32,33] [--duration 300]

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

from app.compiled import STATUS, use_fresh_build  # noqa: E402

use_fresh_build()

import test_participant_prereg as prereg  # noqa: E402


def _seeds(text: str) -> list[int]:
    return [int(s) for s in text.split(",") if s.strip()]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="11,12", help="development seeds (default 11,12)")
    ap.add_argument("--holdout", default="31,32,33", help="hold-out seeds (default 31,32,33)")
    ap.add_argument("--duration", type=float, default=prereg.FULL_S, help="trial length, s (default 300)")
    args = ap.parse_args(argv)
    print(f"hot path: {STATUS[1]}; trials of {args.duration:g} s", file=sys.stderr)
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
