"""`teleop identify SESSION.h5... [--out RIG.yaml]`: the simulated rig's parameters from a rig's benchtop
sessions (the estimators: app/analysis/identify/; the simulated rig's own assumptions: app/devices/sim/params.py), as a table and, with --out, as a rig file of a simulated rig that
`teleop run --rig` and `teleop gui --rig` then simulate.

Which trials count: every completed (or aborted, up to its last steady step) benchtop trial of the
files — known-torque steps (`benchtop_ankle_torque_accuracy`, `benchtop_cable_loading`) for the gauges
and the cable, and the mid-air position sweep (`benchtop_ankle_position`) for the drum servo. A test that is missing
leaves its parameters at the simulated rig's assumptions, and the table says so. Not identified: the
wrist's torque-constant error — in the static test the joint comes to rest anywhere in its friction
band (≈ 0.02 N·m, 5 % of the test's mean torque), which swamps a few-% gain error in a straight-line
fit (on the simulated rig it gave 0.064 for a true 0.031); it stays the benchtop-calibrated value.

Exit codes: 0 identified (something), 2 bad input (no usable benchtop trial, a file that is not a
session file, an --out that exists without --force)."""

from __future__ import annotations

import argparse
import datetime as dt
import re
import sys
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import TypeVar

import numpy as np
import yaml

from app.analysis.identify.cable import fit_cable
from app.analysis.identify.gauges import fit_gauges
from app.analysis.identify.result import estimates, rig_text, table
from app.analysis.identify.servo import fit_servo, measured_response
from app.analysis.identify.steps import StepMeans, step_means
from app.core.params import DeviceParams
from app.core.vocabulary import Mode
from app.devices.rig_file import RIG_ID_MAX
from app.devices.sim.params import SimParams
from app.recording.reader import SessionFileError, TrialInfo, read_session

EXIT_OK, EXIT_BAD_INPUT = 0, 2
LOAD_READS = ("benchtop_measured", "digit_torque_nm", "motor_angle_cmd_deg", "motor_angle_deg", "digit_angle_deg")
USABLE = ("completed", "aborted", "interrupted")
T = TypeVar("T")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="teleop identify",
        description="The simulated rig's physical parameters (strain gauges, drive, Bowden cable, drum servo) "
                    "fitted to a rig's benchtop session files: a table with standard errors, the rig's k_c of "
                    "Eq. 1, and with --out a rig file of a simulated rig that `teleop run --rig` and "
                    "`teleop gui --rig` simulate.",
        epilog="Record on the rig: protocols/benchtop_cable_loading.yaml, benchtop_ankle_torque_accuracy.yaml "
               "(gauges, cable, drive) and benchtop_ankle_position.yaml (drum servo). Exit 0 identified, 2 bad "
               "input. Models and resolution: docs/simulation.md, 'Identified, not copied'.")
    p.add_argument("sessions", nargs="+", metavar="SESSION.h5", help="benchtop session files of one rig")
    p.add_argument("--out", default=None, metavar="RIG.yaml",
                   help="write the identified simulated rig's rig file (backend: sim, with a sim: section)")
    p.add_argument("--name", default=None,
                   help="the rig's name in that file (default: the file's stem; ASCII, at most 32 characters)")
    p.add_argument("--figure", default=None, metavar="PNG",
                   help="draw the fits (default with --out: <out stem>_identify.png beside it)")
    p.add_argument("--force", action="store_true", help="replace --out if it exists")
    return p


def _device(attrs: dict) -> tuple[DeviceParams, dict | None]:
    """The source rig's device constants (its rig file's `device:` as recorded), or the defaults."""
    text = str(attrs.get("rig_yaml", "") or "")
    try:
        tree = yaml.safe_load(text) if text else None
    except yaml.YAMLError:
        tree = None
    device = tree.get("device") if isinstance(tree, dict) and isinstance(tree.get("device"), dict) else None
    try:
        return (DeviceParams(**device) if device else DeviceParams()), device
    except (TypeError, ValueError):
        return DeviceParams(), None


def _k_c(loads: list[StepMeans], device: DeviceParams) -> str:
    """The controller's k_c of Eq. 1 for this rig (app/analysis/cable.py) from the steps trials of the widest
    load range (the loaded-cable test's, the same steps `teleop analyze` fits), as a line."""
    from app.analysis.cable import estimate_k_c

    if not loads:
        return ""
    top = max(float(np.max(s.values)) for s in loads)
    wide = [s for s in loads if float(np.max(s.values)) >= 0.9 * top]  # the loaded-cable range, as teleop analyze
    cat = {k: np.concatenate([s.means[k] for s in wide]) for k in ("motor_angle_cmd_deg", "digit_angle_deg",
                                                                     "digit_torque_nm")}
    try:
        fit = estimate_k_c(cat["motor_angle_cmd_deg"], cat["digit_angle_deg"], cat["digit_torque_nm"],
                           device.drum_per_digit)
    except ValueError as exc:
        return f"k_c of Eq. 1 not estimated: {exc}"
    return (f"k_c of Eq. 1 for this rig (the protocols' gains.k_c_deg_per_nm): {fit.k_c_deg_per_nm:.4f} drum °/N·m "
            f"(heel {fit.slope_deg_per_nm[0]:.4f}, toes {fit.slope_deg_per_nm[1]:.4f}, {fit.slope_deg_per_nm[2]:.4f})")


def _known_torques(steps: StepMeans, path: str) -> StepMeans:
    """The steps with their known torques: `benchtop_measured` (the rig's load cell on aux), or, when the
    rig recorded none (NaN: no load cell, masses hung by hand), the protocol's step values
    (`benchtop_reference`), said on stderr."""
    if np.all(np.isfinite(steps.means["benchtop_measured"])):
        return steps
    print(f"teleop identify: {path} [{steps.trial}]: no known torque recorded (benchtop_measured is NaN); "
          "taking the protocol's step values (benchtop_reference) as the torques applied", file=sys.stderr)
    means = {**steps.means, "benchtop_measured": steps.means["benchtop_reference"]}
    path_ = None if steps.path is None else {**steps.path, "benchtop_measured": steps.path["benchtop_reference"]}
    return replace(steps, means=means, path=path_)


def _fit(what: str, fit: Callable[[], T]) -> T | None:
    """The fit, or None with the reason on stderr (the other fits still run)."""
    try:
        return fit()
    except (ValueError, np.linalg.LinAlgError) as exc:
        print(f"teleop identify: {what} not identified: {exc}", file=sys.stderr)
        return None


def _default(sim: SimParams, group: str, name: str) -> float | None:
    """The simulated rig's assumption for a parameter (None for one it draws per seed, e.g. a gauge's gain)."""
    v = getattr(getattr(sim, group), name, None)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def identify_main(argv: list[str]) -> int:
    args = build_parser().parse_args(argv)
    out = Path(args.out) if args.out else None
    if out is not None and out.exists() and not args.force:
        print(f"teleop identify: error: {out} exists; give another --out or --force to replace it", file=sys.stderr)
        return EXIT_BAD_INPUT
    loads: list[StepMeans] = []
    sweeps: list[tuple[str, TrialInfo]] = []
    used: list[str] = []
    device, device_yaml = DeviceParams(), None
    for path in args.sessions:
        try:
            session = read_session(path)
        except (SessionFileError, OSError) as exc:
            print(f"teleop identify: error: {path}: {exc}", file=sys.stderr)
            return EXIT_BAD_INPUT
        if device_yaml is None:
            device, device_yaml = _device(dict(session.attrs))
        for info in session.trials:
            if info.status not in USABLE or not info.benchtop_json:
                continue
            try:
                if info.mode == Mode.ANKLE_TORQUE_ACCURACY:
                    loads.append(_known_torques(step_means(path, info, LOAD_READS + ("benchtop_reference",),
                                                           ("motor_angle_deg", "benchtop_measured",
                                                            "benchtop_reference")), path))
                elif info.mode == Mode.ANKLE_POSITION_RESPONSE:
                    sweeps.append((path, info))
                else:
                    continue
            except (ValueError, KeyError, SessionFileError) as exc:
                print(f"teleop identify: skipped {path} [{info.key}]: {exc}", file=sys.stderr)
                continue
            used.append(f"{path} [{info.key}, {info.status}]")
    if not used:
        print("teleop identify: error: no usable benchtop trial in the files; record benchtop_cable_loading, "
              "benchtop_ankle_torque_accuracy and benchtop_ankle_position on the rig",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    sim = SimParams()
    pros = sim.prosthesis
    gauges = _fit("gauges", lambda: fit_gauges(loads)) if loads else None
    cable = _fit("cable", lambda: fit_cable(loads, device.drum_per_digit, pros.cable_bedding_torque_nm,
                                            pros.bowden_play_taut_nm)) if loads else None
    points = _fit("drum servo", lambda: measured_response(*sweeps[0])) if sweeps else None
    servo = _fit("drum servo", lambda: fit_servo(*points, pros.servo_damping_ratio)) if points else None
    rows = [replace(r, default=_default(sim, r.group, r.name)) for r in estimates(gauges, cable, servo, device)]
    print(f"identified from {len(used)} benchtop trial(s):")
    for u in used:
        print(f"  {u}")
    print(table(rows))
    k_c = _k_c(loads, device)
    if k_c:
        print(k_c)
    missing = [name for name, fit in (("gauges and cable (benchtop_cable_loading / benchtop_ankle_torque_accuracy)",
                                       gauges), ("drum servo (benchtop_ankle_position)", servo)) if fit is None]
    for m in missing:
        print(f"not identified: {m} (no usable trial, or its fit failed: see above); the simulated rig keeps "
              "its assumptions")
    if out is not None:
        when = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(out.name + ".tmp")
        name = re.sub(r"[^A-Za-z0-9_.-]+", "-", args.name or out.stem).strip("-")[:RIG_ID_MAX] or "identified"
        tmp.write_text(rig_text(rows, name, used, device_yaml, when, k_c), encoding="utf-8")
        tmp.replace(out)
        print(f"wrote {out}: teleop run PROTOCOL --rig {out} --participant ID")
    figure = Path(args.figure) if args.figure else (out.with_name(out.stem + "_identify.png") if out else None)
    if figure is not None:
        from app.analysis.identify.figures import identify_figure, save

        figure.parent.mkdir(parents=True, exist_ok=True)
        save(identify_figure(loads, gauges, cable, points, servo, device.drum_per_digit), str(figure))
        print(f"wrote {figure}: the fits against the steps and the sweep")
    return EXIT_OK
