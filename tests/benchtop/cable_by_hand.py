"""The loaded-cable test's slope worked out by hand from the simulated rig's physical parameters: the
independent expectation the k_c tests compare `teleop analyze`'s estimate with."""

from __future__ import annotations

import math

import numpy as np

from app.core.params import DeviceParams
from app.devices.sim.params import SimParams


def by_hand_slope_deg_per_nm(known_nm: np.ndarray, k_n_per_m: float | None = None) -> float:
    """The slope dy/dτ that cable, drive, bedding and conduit friction give over the test's steps,
    from the physical parameters alone: per step, y = τ·(r_d/r_pm)/(k·r_d²) (EA 4e5 N at r_d 5 cm:
    17.45 N·m/°) + C_s·τ + (r_d/r_pm)·s_b·(1 − e^{−τ/τ_b}) ± (r_d/r_pm)·(μβ·τ/k + play/2 where the
    cable is slack), + on a loading step (the drive point trails the drum), − on an unloading one;
    then the least-squares slope over the steps. `k_n_per_m`: another cable than the simulated rig's."""
    p, dev = SimParams().prosthesis, DeviceParams()
    g = dev.digit_radius_m / dev.motor_drum_radius_m
    k = p.cable_stiffness_n_per_m if k_n_per_m is None else k_n_per_m
    k_digit = k * dev.digit_radius_m ** 2 * math.pi / 180.0
    tau = known_nm
    sign = np.sign(np.diff(tau, prepend=0.0))
    band = p.bowden_capstan_mu_beta * tau / k_digit + 0.5 * p.bowden_play_deg * np.clip(1.0 - tau / p.bowden_play_taut_nm, 0, 1)
    y = (g / k_digit + p.drive_static_compliance_deg_per_nm) * tau + g * (
        p.cable_bedding_stretch_deg * (1.0 - np.exp(-tau / p.cable_bedding_torque_nm)) + sign * band)
    return float(np.polyfit(tau, y, 1)[0])
