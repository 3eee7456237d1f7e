"""What sets the simulated participant's wrist error on day 1's torque targets (docs/simulation.md, "Day 1
vs day 2, diagnosed"; bench/participant_naive_terms.py is the full table).

Short walking trials with the anticipation skill w held (no learning), the error over the stance of
the cycles in the last 15 s. The claims checked, each against a value computed independently of the
participant model where one exists:
- a naive participant (w = 0.6) errs about twice a trained one (w = 1) on the torque target;
- that excess is the chase of the screen's delayed view: the closed-form chase cost from the target
  alone, (1 − w)·RMS(target(t − delay) − target(t − lag)), added in quadrature to the trained error,
  gives the naive error; with a 1 ms visual delay most of it goes;
- the virtual spring (Eq. 5) moves the naive error by little;
- the same motor noise on both targets never lets the torque error catch up with the position
  error (why a variability that falls slowly, over days, cannot make day 1 worse than day 2).
"""

from __future__ import annotations

from functools import cache

import numpy as np
from participant_runs import held_skill, last_cycles

from app.core.params import Fit, Gains
from app.devices.sim.backend import SimBackend
from app.devices.sim.params import WristSimParams
from app.runtime.clock import VirtualClock
from app.runtime.dryrun import walking_spec
from app.runtime.memory import MemorySink
from app.runtime.trial import StopRequest, run_trial

SEED = 5
DURATION_S = 30.0
WINDOW_S = 15.0


def _rms(x: np.ndarray, cycles: list[np.ndarray]) -> float:
    return float(np.mean([np.sqrt(np.mean(x[c] ** 2)) for c in cycles]))


@cache
def trial(traj: str, skill: float, k_w: float | None = None, noise_scale: float = 1.0,
          visual_delay_s: float | None = None) -> tuple[float, float]:
    """(wrist error °, closed-form chase cost °) of one walking trial of the default participant."""
    mode = "torque" if "plantarflexion" in traj else "position"
    base = WristSimParams()
    extra: dict[str, float] = {"motor_noise_sd_deg": base.motor_noise_sd_deg * noise_scale}
    if visual_delay_s is not None:
        extra["visual_delay_s"] = visual_delay_s
    backend = SimBackend(seed=SEED, params=held_skill(skill, **extra))
    backend.open()
    gains = Gains(k_w_nm_per_deg=k_w) if k_w is not None else None
    spec = walking_spec(mode=mode, haptics=mode == "torque", traj=traj, duration_s=DURATION_S,
                        ilc_last_s=DURATION_S / 3.0, gains=gains)
    sink = MemorySink()
    run_trial(0, spec, backend, Fit(), sink, VirtualClock(), StopRequest())
    backend.close()
    cols = sink.columns()
    cycles = last_cycles(cols, WINDOW_S, stance_only=mode == "torque")
    target = cols["wrist_desired_deg"]
    err = _rms(target - cols["wrist_angle_deg"], cycles)
    d, g = round(base.visual_delay_s * 1000), round(base.reaction_lag_s * 1000)
    seen = np.concatenate([np.zeros(d), target[:-d]])
    anticipated = np.concatenate([np.zeros(g), target[:-g]])
    return err, (1.0 - skill) * _rms(seen - anticipated, cycles)


def test_a_naive_participant_errs_about_twice_a_trained_one_on_the_torque_target():
    naive, _ = trial("less_plantarflexion.csv", 0.6)
    trained, _ = trial("less_plantarflexion.csv", 1.0)
    assert 1.6 <= naive <= 2.8
    assert 0.6 <= trained <= 1.3
    assert 1.7 <= naive / trained <= 3.2


def test_the_naive_excess_is_the_chase_of_the_delayed_view():
    naive, chase = trial("less_plantarflexion.csv", 0.6)
    trained, _ = trial("less_plantarflexion.csv", 1.0)
    assert 1.5 <= chase <= 2.3  # from the target alone
    assert abs(np.hypot(chase, trained) - naive) <= 0.15 * naive
    no_delay, _ = trial("less_plantarflexion.csv", 0.6, visual_delay_s=0.001)
    assert no_delay <= 0.5 * naive


def test_the_virtual_spring_moves_the_naive_error_by_little():
    with_spring, _ = trial("less_plantarflexion.csv", 0.6)
    without, _ = trial("less_plantarflexion.csv", 0.6, k_w=0.0)
    assert abs(with_spring - without) <= 0.3


def test_the_same_motor_noise_on_both_targets_never_closes_the_gap():
    """Trained participant, motor noise ×1, ×2, ×3 on both targets (a variability that falls slowly, over
    days, is nearly as high on day 2 as on day 1): the position target's error stays above the torque
    target's, and the gap widens rather than closes."""
    gaps = []
    for k in (1.0, 2.0, 3.0):
        torque, _ = trial("less_plantarflexion.csv", 1.0, noise_scale=k)
        position, _ = trial("passive_walking.csv", 1.0, noise_scale=k)
        gaps.append(position - torque)
    assert min(gaps) >= 0.7
    assert gaps[2] > gaps[0]
