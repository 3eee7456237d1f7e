"""Why a naive simulated participant is hardly worse than a trained one on day 1's torque targets:
the wrist error of one walking trial with the anticipation skill w held (no learning), each model
term removed in turn, next to closed-form estimates of the same terms from the target alone.

    python bench/participant_naive_terms.py [--seed 11] [--duration 60] [--trajs less,more,passive,active]
    python bench/participant_naive_terms.py --required [--seed 11] [--duration 300]   # what P2 would need

Per trajectory (torque trials: stance only, as their display and the analysis) and per participant
(w = 0.6 naive, w = 0.85 and 0.94 as in day 1's two testing trials' last 30 s, w = 1 trained):
the per-cycle wrist RMS over the last 30 s with the default model and with one term removed:
motor noise (motor_noise_sd_deg = 0), the visual delay (1 ms instead of 200 ms), the visual
correction (gain 0), the virtual spring / haptic torque (k_w = 0, or haptics off), the residual lag.
Closed form, from the target alone (no simulation): the target's RMS, its speed, and what chasing the
delayed view costs, (1 − w)·RMS(target(t − delay) − target(t − lag)), the error of an aim that is
only the mix of the anticipated and the seen target.

`--required`: a sensitivity analysis, not a model change (nothing here sets a default). The prereg's
two days of one participant (learning as default) with the motor noise of a less practised person,
motor_noise_sd_deg × k: (a) on both days (a slow process: variability that falls over days of
practice is nearly as high on day 2 as on day 1), (b) on day 1 only (the bound: all the excess gone
by day 2; day 2 continues from day 1's learned state on a fresh backend).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "sim"))

import app.compiled  # noqa: E402

app.compiled.use_fresh_build()

import numpy as np  # noqa: E402
from participant_runs import day_errors, last_cycles  # noqa: E402 - tests/sim on the path

from app.core.params import Fit, Gains  # noqa: E402
from app.devices.sim.backend import SimBackend  # noqa: E402
from app.devices.sim.params import SimParams  # noqa: E402
from app.runtime.clock import VirtualClock  # noqa: E402
from app.runtime.dryrun import walking_spec  # noqa: E402
from app.runtime.memory import MemorySink  # noqa: E402
from app.runtime.trial import StopRequest, run_trial  # noqa: E402

TRAJS = {"less": ("torque", "less_plantarflexion.csv"), "more": ("torque", "more_plantarflexion.csv"),
         "passive": ("position", "passive_walking.csv"), "active": ("position", "active_push_off.csv")}


def _rms(x: np.ndarray, wins: list[np.ndarray]) -> float:
    return float(np.mean([np.sqrt(np.mean(x[w] ** 2)) for w in wins]))


def run(seed: int, mode: str, traj: str, skill: float, duration_s: float, gains: Gains | None = None,
        haptics: bool | None = None, **wrist: float) -> dict:
    p = SimParams()
    params = dataclasses.replace(p, wrist=dataclasses.replace(p.wrist, ff_initial_skill_fraction=skill,
                                                              ff_learning_rate_per_s=0.0, **wrist))
    backend = SimBackend(seed=seed, params=params)
    backend.open()
    spec = walking_spec(mode=mode, haptics=(mode == "torque") if haptics is None else haptics, traj=traj,
                        duration_s=duration_s, ilc_last_s=duration_s * 0.3, gains=gains)
    sink = MemorySink()
    run_trial(0, spec, backend, Fit(), sink, VirtualClock(), StopRequest())
    backend.close()
    return sink.columns()


def closed_form(cols: dict, stance_only: bool, skill: float, delay_s: float, lag_s: float) -> dict[str, float]:
    """Target-only estimates over the same cycles (dt = 1 ms)."""
    wins = last_cycles(cols, 30.0, stance_only)
    tgt = cols["wrist_desired_deg"]
    d, g = round(delay_s * 1000), round(lag_s * 1000)
    seen = np.concatenate([np.zeros(d), tgt[:-d]])
    ant = np.concatenate([np.zeros(g), tgt[:-g]]) if g else tgt
    speed = np.abs(np.gradient(tgt, 0.001))
    return {"target_rms_deg": _rms(tgt - np.mean(np.concatenate([tgt[w] for w in wins])), wins),
            "target_peak_speed_deg_s": float(np.mean([speed[w].max() for w in wins])),
            "chase_error_deg": (1.0 - skill) * _rms(seen - ant, wins),
            "lag_error_deg": _rms(tgt - ant, wins)}


def required(seed: int, duration_s: float, scales: list[float]) -> None:
    """Day 1 / day 2 wrist error with the noise × k on both days and on day 1 only."""
    import test_participant_prereg as prereg

    base = SimParams()
    rate = base.wrist.ff_learning_rate_per_s * prereg.FULL_S / duration_s

    def params(k: float) -> SimParams:
        return dataclasses.replace(base, wrist=dataclasses.replace(
            base.wrist, ff_learning_rate_per_s=rate, motor_noise_sd_deg=base.wrist.motor_noise_sd_deg * k))

    for k in scales:
        b1 = SimBackend(seed=seed, params=params(k))
        b1.open()
        d1 = day_errors(b1, prereg.DAY1, duration_s)
        state = b1.participant_learned_state()
        both = day_errors(b1, prereg.DAY2, duration_s)
        b1.close()
        b2 = SimBackend(seed=seed, params=params(1.0))
        b2.open()
        b2.restore_participant_learned_state(state)
        only1 = day_errors(b2, prereg.DAY2, duration_s)
        b2.close()
        print(f"noise x{k:g}: day 1 {np.mean(d1):.2f} deg {np.round(d1, 2).tolist()} | (a) on both days: day 2 "
              f"{np.mean(both):.2f} deg, P2 {'held' if np.mean(d1) > np.mean(both) else 'FAILED'} | (b) day 1 only: "
              f"day 2 {np.mean(only1):.2f} deg, P2 {'held' if np.mean(d1) > np.mean(only1) else 'FAILED'}", flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--trajs", default="less,more,passive,active")
    ap.add_argument("--skills", default="0.6,0.85,0.94,1.0")
    ap.add_argument("--required", action="store_true", help="day 1 vs day 2 with the motor noise x k (sensitivity)")
    ap.add_argument("--scales", default="1,1.5,2,3,4", help="the k of --required")
    args = ap.parse_args(argv)
    print(f"hot path: {app.compiled.STATUS[1]}; trials of {args.duration:g} s, seed {args.seed}", file=sys.stderr)
    if args.required:
        required(args.seed, args.duration, [float(k) for k in args.scales.split(",")])
        return 0
    w = SimParams().wrist
    for key in args.trajs.split(","):
        mode, traj = TRAJS[key]
        stance = mode == "torque"
        no_spring = Gains(k_w_nm_per_deg=0.0) if stance else None
        for skill in (float(s) for s in args.skills.split(",")):
            variants = {"default": {}, "no motor noise": {"motor_noise_sd_deg": 0.0},
                        "visual delay 1 ms": {"visual_delay_s": 0.001},
                        "no visual correction": {"visual_feedback_gain_per_s": 0.0},
                        "no residual lag": {"reaction_lag_s": 0.0},
                        "no noise, no lag": {"motor_noise_sd_deg": 0.0, "reaction_lag_s": 0.0}}
            res = {}
            base = None
            for label, wrist in variants.items():
                cols = run(args.seed, mode, traj, skill, args.duration, **wrist)
                if base is None:
                    base = cols
                res[label] = _rms(cols["wrist_desired_deg"] - cols["wrist_angle_deg"], last_cycles(cols, 30.0, stance))
            cols = (run(args.seed, mode, traj, skill, args.duration, gains=no_spring) if stance
                    else run(args.seed, mode, traj, skill, args.duration, haptics=True))
            res["virtual spring off (k_w 0)" if stance else "haptics ON"] = _rms(
                cols["wrist_desired_deg"] - cols["wrist_angle_deg"], last_cycles(cols, 30.0, stance))
            assert base is not None
            cf = closed_form(base, stance, skill, w.visual_delay_s, w.reaction_lag_s)
            exo = _rms(base["wrist_torque_cmd_nm"], last_cycles(base, 30.0, stance))
            print(f"{traj} ({mode}{', stance' if stance else ''}), w = {skill}: "
                  + ", ".join(f"{k} {v:.2f}" for k, v in res.items())
                  + f" deg | target RMS {cf['target_rms_deg']:.2f} deg, peak speed {cf['target_peak_speed_deg_s']:.0f} deg/s, "
                  f"chase (1-w)*delay {cf['chase_error_deg']:.2f} deg, residual lag {cf['lag_error_deg']:.2f} deg, "
                  f"exo torque RMS {exo:.3f} N*m", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
