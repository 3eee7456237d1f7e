"""`teleop rig zero RIG.yaml`: tare the strain gauges and record the digit encoder offsets at the known
pose, from the live target, into a dated zero file beside the rig file (docs/hardware.md §8).

The prosthesis must be **unloaded** (nothing touching the foot) and held at the **zero pose**: ankle at
0° with the prosthetist's fit (`--height-m`, `--toe-offset-deg`), i.e. the digit angles
`app.core.kinematics.ankle_to_digits(0, fit, device)`. With the drives disabled the command reads
`--ticks` samples and writes `<rig stem>.zero-YYYYMMDD-HHMMSS.yaml`:

    gauge_offset_v:   {heel: V, toe_lateral: V, toe_medial: V}       # the gauge volts read unloaded
    digit_offset_deg: {heel: deg, toe_lateral: deg, toe_medial: deg} # encoder offsets that read the zero pose

computed through the rig file's current calibration (with any zero it already applies): a gauge's new
offset is `offset_v + mean(N·m)/nm_per_v` (so it then reads 0 N·m unloaded), an encoder's new offset is
`offset_deg + (pose deg − mean deg)`. A rig file with `zero: latest` applies the newest such file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import yaml

from app.core.kinematics import ankle_to_digits
from app.core.params import DIGIT_NAMES, Fit
from app.devices.arming import read_disabled
from app.devices.errors import HandshakeError, RigFault
from app.devices.rig import Rig

ZERO_TICKS = 500
"""Samples averaged (0.5 s at 1 kHz)."""
POSE_TOLERANCE_DEG = 10.0
"""A digit further than this from the zero pose: the prosthesis is not at the pose; nothing is written."""


class ZeroError(Exception):
    """The zero could not be taken; the message says why and what to do. Nothing was written."""


@dataclass(frozen=True)
class Zero:
    gauge_offset_v: tuple[float, float, float]
    digit_offset_deg: tuple[float, float, float]
    measured_nm: tuple[float, float, float]
    """The mean gauge readings before the tare (through the old offsets)."""
    measured_deg: tuple[float, float, float]
    pose_deg: tuple[float, float, float]
    ticks: int


def compute_zero(rig: Rig, samples: list, fit: Fit) -> Zero:  # noqa: ANN001 - SensorSamples
    """The new offsets from samples read unloaded at the zero pose (raises ZeroError if implausible)."""
    n = len(samples)
    if n < 2 or samples[-1].counter <= samples[0].counter:
        raise ZeroError(f"rig {rig.name}: the target's tick counter does not advance; is it streaming?")
    nm = tuple(sum(s.digit_torque_nm[i] for s in samples) / n for i in range(3))
    deg = tuple(sum(s.digit_angle_deg[i] for s in samples) / n for i in range(3))
    if not all(math.isfinite(v) for v in (*nm, *deg)):
        raise ZeroError(f"rig {rig.name}: a gauge or encoder reads NaN; check the wiring")
    try:
        pose = ankle_to_digits(0.0, fit, rig.device)
    except ValueError:
        raise ZeroError(f"rig {rig.name}: no zero pose for height {fit.height_m:g} m with digits of "
                        f"{rig.device.heel_length_m:g} m (heel) and {rig.device.toe_length_m:g} m (toes); give the "
                        "fit's --height-m (less than the heel length)") from None
    far = [f"{DIGIT_NAMES[i]} reads {deg[i]:.1f}°, the pose is {pose[i]:.1f}°" for i in range(3)
           if abs(deg[i] - pose[i]) > POSE_TOLERANCE_DEG]
    if far:
        raise ZeroError(f"rig {rig.name}: not at the zero pose (ankle 0° at height {fit.height_m:g} m, toe offset "
                        f"{fit.toe_offset_deg:g}°): {'; '.join(far)}; hold the prosthesis there (or give the fit "
                        "with --height-m/--toe-offset-deg) and run again")
    cal = rig.calibration
    gauges = tuple(g.offset_v + nm[i] / g.nm_per_v for i, g in enumerate(cal.strain_gauges))
    encoders = tuple(e.offset_deg + (pose[i] - deg[i]) for i, e in enumerate(cal.digit_encoders))
    return Zero(gauges, encoders, nm, deg, pose, n)  # type: ignore[arg-type]


def zero_path(rig_path: str | Path, when: datetime) -> Path:
    p = Path(rig_path)
    return p.parent / f"{p.stem}.zero-{when:%Y%m%d-%H%M%S}.yaml"


def write_zero(rig: Rig, zero: Zero, fit: Fit, when: datetime) -> Path:
    """Write the zero file beside the rig file (never over an existing one)."""
    path = zero_path(rig.path, when)
    if path.exists():
        raise ZeroError(f"{path} exists already; wait a second and run again")
    doc = {
        "rig": rig.name,
        "taken": when.isoformat(timespec="seconds"),
        "fit": {"height_m": fit.height_m, "toe_offset_deg": fit.toe_offset_deg},
        "ticks": zero.ticks,
        "gauge_offset_v": {n: float(zero.gauge_offset_v[i]) for i, n in enumerate(DIGIT_NAMES)},
        "digit_offset_deg": {n: float(zero.digit_offset_deg[i]) for i, n in enumerate(DIGIT_NAMES)},
        "measured": {"gauge_nm": {n: float(zero.measured_nm[i]) for i, n in enumerate(DIGIT_NAMES)},
                     "digit_deg": {n: float(zero.measured_deg[i]) for i, n in enumerate(DIGIT_NAMES)},
                     "pose_deg": {n: float(zero.pose_deg[i]) for i, n in enumerate(DIGIT_NAMES)}},
    }
    head = (f"# teleop rig zero {Path(rig.path).name}: gauges tared unloaded, digit encoders at the zero pose.\n"
            "# Applied by a rig file with `zero: latest` (the newest file of this name wins).\n")
    tmp = path.with_suffix(".yaml.part")
    tmp.write_text(head + yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    tmp.replace(path)
    return path


def take_zero(rig: Rig, fit: Fit, ticks: int = ZERO_TICKS, seed: int = 0) -> Zero:
    """Connect to the rig's target, read `ticks` samples with the drives disabled, compute the zero."""
    from app.devices.factory import make_backend

    backend = make_backend(rig.backend, seed=seed, device=rig.device, fit=fit, rig=rig)
    connect = getattr(backend, "connect", None)
    try:
        if connect is not None:
            connect()
        backend.open()
        backend.set_condition("seated", "position")
        samples = read_disabled(backend, ticks)
    except HandshakeError as err:
        raise ZeroError(str(err)) from None
    except RigFault as fault:
        raise ZeroError(f"rig {rig.name}: {fault.reason}; nothing was written") from None
    finally:
        backend.close()
    return compute_zero(rig, samples, fit)


def zero_main(rig_arg: str, fit: Fit, ticks: int, now: datetime | None = None) -> int:
    """`teleop rig zero`: exit 0 with the file's path on stdout, 2 with one line on stderr."""
    import sys

    from app.devices.rig_file import RigError, load_rig, resolve_rig_path

    try:
        rig = load_rig(resolve_rig_path(rig_arg))
        zero = take_zero(rig, fit, ticks)
        path = write_zero(rig, zero, fit, now or datetime.now().astimezone())
    except RigError as err:
        print("\n".join(err.messages), file=sys.stderr)
        return 2
    except ZeroError as err:
        print(f"teleop rig zero: {err}", file=sys.stderr)
        return 2
    for i, n in enumerate(DIGIT_NAMES):
        print(f"  {n:12s} gauge {zero.measured_nm[i]:+7.2f} N·m → offset {zero.gauge_offset_v[i]:+.4f} V; "
              f"encoder {zero.measured_deg[i]:6.2f}° (pose {zero.pose_deg[i]:.2f}°) → offset "
              f"{zero.digit_offset_deg[i]:+.3f}°", file=sys.stderr)
    if not load_rig_zero_setting(rig.path):
        print(f"teleop rig zero: note: {rig.path} has no `zero: latest`, so this file is not applied yet",
              file=sys.stderr)
    print(path)
    return 0


def load_rig_zero_setting(rig_path: str) -> bool:
    """Whether the rig file applies its newest zero file (`zero: latest`)."""
    try:
        data = yaml.safe_load(Path(rig_path).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return False
    return isinstance(data, dict) and data.get("zero") == "latest"
