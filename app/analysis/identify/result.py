"""The identified parameters as rows (the simulated rig's parameter, estimate, standard error, unit, the
test it came from), their table, and the rig file (`backend: sim` with a `sim:` section) written from them."""

from __future__ import annotations

import math
from dataclasses import dataclass

import yaml

from app.analysis.identify.cable import CableFit
from app.analysis.identify.gauges import GaugeFit
from app.analysis.identify.servo import ServoFit
from app.core.params import DeviceParams

GAUGE_TESTS = "known torques (accuracy, loaded-cable)"
CABLE_TESTS = "known loads, pose held (loaded-cable, accuracy)"


@dataclass(frozen=True)
class Estimate:
    group: str
    """The `SimParams` group: prosthesis, sensors or wrist."""
    name: str
    value: float
    se: float
    """Standard error (NaN when the method gives none)."""
    unit: str
    source: str
    """Which tests it came from."""
    default: float | None = None
    """The simulated rig's own assumption for this parameter (None: it has none, e.g. a drawn gain)."""


def estimates(gauges: GaugeFit | None, cable: CableFit | None, servo: ServoFit | None, device: DeviceParams) -> list[Estimate]:
    """Every parameter the given fits identify, as the simulated rig names it."""
    out: list[Estimate] = []
    if gauges is not None:
        out.append(Estimate("sensors", "strain_gauge_hysteresis_fraction", gauges.hysteresis_fraction,
                            gauges.hysteresis_se, "–", GAUGE_TESTS))
        for digit, g, se in zip(("heel", "lateral", "medial"), gauges.gains, gauges.gain_se, strict=True):
            out.append(Estimate("sensors", f"strain_gauge_gain_{digit}", g, se, "–", GAUGE_TESTS))
        out.append(Estimate("sensors", "strain_gauge_noise_sd_nm", gauges.noise_sd_nm, math.nan, "N·m",
                            "SD within the steady windows"))
    if cable is not None:
        per_deg = math.pi / 180.0 * device.digit_radius_m ** 2  # N·m/° per N/m: k·r_d²·π/180
        k = 1.0 / cable.cable_compliance_deg_per_nm / per_deg
        k_se = k * cable.cable_compliance_se / cable.cable_compliance_deg_per_nm
        out += [
            Estimate("prosthesis", "drive_static_compliance_deg_per_nm", cable.drive_compliance_deg_per_nm,
                     cable.drive_compliance_se, "drum °/N·m", "drum encoder vs command under " + CABLE_TESTS),
            Estimate("prosthesis", "cable_stiffness_n_per_m", k, k_se, "N/m", CABLE_TESTS),
            Estimate("prosthesis", "cable_bedding_stretch_deg", cable.bedding_stretch_deg, cable.bedding_stretch_se,
                     "digit °", CABLE_TESTS + f"; τ_b held at {cable.bedding_torque_nm:g} N·m"),
            Estimate("prosthesis", "bowden_capstan_mu_beta", cable.capstan_mu_beta, cable.capstan_mu_beta_se, "–",
                     CABLE_TESTS + " (the benchtop routing)"),
            Estimate("prosthesis", "bowden_play_deg", 2.0 * cable.play_half_width_deg,
                     2.0 * cable.play_half_width_se, "digit °", CABLE_TESTS + f"; taut at {cable.taut_torque_nm:g} N·m held"),
        ]
    if servo is not None:
        out.append(Estimate("prosthesis", "servo_natural_frequency_hz", servo.natural_frequency_hz,
                            servo.natural_frequency_se, "Hz",
                            f"mid-air position sweep, drum vs command (ζ held at {servo.damping_ratio:g})"))
    return out


def _fmt(v: float) -> str:
    return "–" if not math.isfinite(v) else f"{v:.4g}"


def table(rows: list[Estimate]) -> str:
    """A plain-text table: parameter, estimate ± SE, the simulated rig's assumption, unit, from."""
    head = ("parameter", "estimate", "± SE", "sim default", "unit", "from")
    body = [(f"{r.group}.{r.name}", _fmt(r.value), _fmt(r.se), _fmt(math.nan if r.default is None else r.default), r.unit, r.source)
            for r in rows]
    widths = [max(len(str(x[i])) for x in [head, *body]) for i in range(5)]
    lines = ["  ".join(str(c).ljust(w) for c, w in zip(row[:5], widths, strict=True)) + "  " + row[5]
             for row in [head, *body]]
    return "\n".join(lines)


def rig_text(rows: list[Estimate], name: str, sources: list[str], device: dict | None, when: str,
             note: str = "") -> str:
    """The rig file of the identified simulated rig: `backend: sim`, the source rig's `device:` constants,
    and a `sim:` section with every estimate (a comment each: ± SE and the tests it came from)."""
    lines = [f"# A simulated rig identified by `teleop identify` ({when}) from the benchtop sessions:"]
    lines += [f"#   {s}" for s in sources]
    if note:
        lines.append(f"# {note}")
    lines += ["# Parameters not listed keep the simulated rig's own assumptions (docs/simulation.md).",
              f"#   teleop run PROTOCOL --rig {name}.yaml --participant ID", "",
              f"rig: {name}", f"description: simulated rig identified from {len(sources)} benchtop session file(s)",
              "backend: sim", "arming: none"]
    if device:
        lines += ["", yaml.safe_dump({"device": device}, sort_keys=False).rstrip()]
    lines += ["", "sim:"]
    for group in ("prosthesis", "sensors", "wrist"):
        mine = [r for r in rows if r.group == group]
        if not mine:
            continue
        lines.append(f"  {group}:")
        for r in mine:
            se = f" ± {r.se:.3g}" if math.isfinite(r.se) else ""
            lines.append(f"    {r.name}: {r.value:.6g}   # {se.strip() or 'no SE'} {r.unit}; {r.source}")
    return "\n".join(lines) + "\n"
