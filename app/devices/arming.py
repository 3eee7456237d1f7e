"""The pre-trial check of a rig that needs arming (`arming: required`, docs/hardware.md §6).

Before each trial the runner reads `CHECK_TICKS` samples with the drives **disabled** (the commands
hold the drums where they are and ask for no wrist torque) and checks them:

* the stream is alive (the rig's tick counter advances) and every reading is finite;
* every sensor reads within its physical range (the rig file's device: wrist within ±`wrist_range_deg`,
  digits within `digit_angle_min_deg`…`digit_angle_max_deg`, gauges within the digit torque limits);
* in an unloaded posture (`UNLOADED_POSTURES`: seated, benchtop) every gauge reads near zero
  (|mean| ≤ `GAUGE_ZERO_TOL_NM`): a drifted zero is found here, before it biases a trial
  (`teleop rig zero RIG.yaml` tares the gauges).

A failed check raises `ArmingRefused` with one line that says what is wrong and what to do; nothing has
moved (the drives stayed disabled). A rig fault reported during the check (hardware E-stop pressed,
amplifier fault, link lost) refuses the same way. Only after a passing check do the trial's commands
enable the drives.
"""

from __future__ import annotations

import math

from app.core.params import DIGIT_NAMES, DeviceParams
from app.core.samples import RigCommand, SensorSample
from app.devices.backend import Backend
from app.devices.errors import RigFault

CHECK_TICKS = 20
"""Samples read (drives disabled) before each trial: 20 ms at 1 kHz."""
GAUGE_ZERO_TOL_NM = 5.0
"""How far from zero an unloaded gauge may read (mean over the check): about 3× the gauge error the
paper measured (1.7 N·m)."""
UNLOADED_POSTURES = ("seated", "benchtop")
"""Postures in which nothing loads the prosthesis at the start of a trial (standing and walking
participants stand on it)."""


class ArmingRefused(Exception):
    """The pre-trial check failed: the drives were not enabled. `str()` is one line for the operator."""


def check_samples(samples: list[SensorSample], device: DeviceParams, posture: str,
                  gauge_zero_tol_nm: float = GAUGE_ZERO_TOL_NM) -> list[str]:
    """Every problem with these samples (read with the drives disabled), as short phrases; [] when armed."""
    problems: list[str] = []
    if len(samples) < 2 or samples[-1].counter <= samples[0].counter:
        problems.append("the rig's tick counter does not advance (no sensor stream)")
    for s in samples:
        values = (s.wrist_angle_deg, *s.digit_angle_deg, *s.digit_torque_nm, *s.motor_angle_deg)
        if not all(math.isfinite(v) for v in values):
            problems.append("a sensor reads NaN or infinity")
            return problems
    last = samples[-1] if samples else None
    if last is None:
        return problems
    w = device.wrist_range_deg
    if not -w <= last.wrist_angle_deg <= w:
        problems.append(f"wrist encoder {last.wrist_angle_deg:.1f}° outside ±{w:g}°")
    lo, hi = device.digit_angle_min_deg, device.digit_angle_max_deg
    limits = device.digit_torque_max_nm
    for i, name in enumerate(DIGIT_NAMES):
        a = last.digit_angle_deg[i]
        if not lo <= a <= hi:
            problems.append(f"{name} encoder {a:.1f}° outside {lo:g}…{hi:g}°")
        tau = last.digit_torque_nm[i]
        if not -limits[i] <= tau <= limits[i]:
            problems.append(f"{name} gauge {tau:.1f} N·m outside ±{limits[i]:g} N·m")
    if posture in UNLOADED_POSTURES:
        for i, name in enumerate(DIGIT_NAMES):
            mean = sum(s.digit_torque_nm[i] for s in samples) / len(samples)
            if abs(mean) > gauge_zero_tol_nm:
                problems.append(f"{name} gauge reads {mean:+.1f} N·m unloaded (more than ±{gauge_zero_tol_nm:g} N·m)")
    return problems


def read_disabled(backend: Backend, ticks: int) -> list[SensorSample]:
    """`ticks` samples, each answered with a command that keeps the drives disabled (drums held where
    they are, no wrist torque): a lockstep target advances, a free-running one is kept from its watchdog."""
    out: list[SensorSample] = []
    for _ in range(ticks):
        s = backend.read()
        out.append(s)
        backend.write(RigCommand(0.0, s.motor_angle_deg, False))
    return out


def pre_trial_check(backend: Backend, device: DeviceParams, posture: str, rig_name: str = "",
                    ticks: int = CHECK_TICKS) -> list[SensorSample]:
    """Read and check `ticks` samples with the drives disabled; raise `ArmingRefused` on any problem."""
    who = f"rig {rig_name}" if rig_name else "the rig"
    try:
        samples = read_disabled(backend, ticks)
    except RigFault as fault:
        raise ArmingRefused(f"{who}: drives not enabled: {fault.reason}; clear the cause, then start again") from None
    reset = getattr(backend, "reset_link_stats", None)
    if reset is not None:  # the check's ticks are not the trial's: its link figures (and arming) start now
        reset()
    problems = check_samples(samples, device, posture)
    if problems:
        hint = ("; tare the gauges unloaded with `teleop rig zero RIG.yaml` (and `zero: latest` in the rig file)"
                if any("unloaded" in p for p in problems) else "; check the sensor wiring and the rig file's calibration")
        raise ArmingRefused(f"{who}: drives not enabled, the pre-trial check failed: {'; '.join(problems)}{hint}")
    return samples
