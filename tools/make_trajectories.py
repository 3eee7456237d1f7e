"""Derive the four walking trajectories in trajectories/ from the normative ankle curves.

    python tools/make_trajectories.py            # rewrite trajectories/*.csv
    python tools/make_trajectories.py --check    # exit 1 if the committed files differ
    python tools/make_trajectories.py --out DIR  # write elsewhere (the tests do)

Source: trajectories/source/fukuchi2018_treadmill_0p8-1p0ms_right_ankle.csv, one mean gait cycle of
healthy walking at 0.8–1.0 m/s (the paper's speed), 101 samples, 0 % = heel strike. From
Fukuchi C.A., Fukuchi R.K., Duarte M. (2018), PeerJ 6:e4640, doi:10.6084/m9.figshare.5722711,
CC BY 4.0 (see trajectories/source/README.md). The paper (Welker et al., Sec. V-B) used Arnold et al.
2013, which is CC BY-NC; this open dataset stands in for it.

Outputs (wrist degrees, extension positive; the README's sign conventions, "The control laws"):
- passive_walking.csv      (gait)   position control, Eq. 1: wrist = ankle / alpha.
- active_push_off.csv      (gait)   the same with a deeper, smooth push-off plantarflexion dip.
- less_plantarflexion.csv  (stance) torque control, Eq. 3: wrist extension at push-off removes
                                    ~15 % of the peak normative moment.
- more_plantarflexion.csv  (stance) wrist flexion at push-off adds ~15 %.

Pure Python arithmetic and fixed formatting: re-running reproduces the files byte for byte.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from app.core.params import DeviceParams, Gains  # noqa: E402

SOURCE = REPO / "trajectories" / "source" / "fukuchi2018_treadmill_0p8-1p0ms_right_ankle.csv"
OUT_DIR = REPO / "trajectories"

ATTRIBUTION = (
    "Derived from Fukuchi C.A., Fukuchi R.K., Duarte M. (2018) 'A public dataset of overground and",
    "treadmill walking kinematics and kinetics in healthy individuals', PeerJ 6:e4640; data on figshare,",
    "doi:10.6084/m9.figshare.5722711, licensed CC BY 4.0 (https://creativecommons.org/licenses/by/4.0/).",
    "Source curve: mean of 42 subjects' treadmill trials at 0.80-1.00 m/s (trajectories/source/).",
    "Changes: derived as described below by tools/make_trajectories.py; do not edit by hand.",
)

BODY_MASS_KG = 80.0
"""Body mass that turns the normative moment (N·m/kg) into N·m (assumption: a typical adult)."""
ACTIVE_PEAK_PLANTARFLEXION_DEG = -14.0
"""Active push-off: deepest ankle angle, instead of the normative −7.9° (issue 3)."""
ACTIVE_HALF_WIDTH_PCT = 12.0
"""Half-width of the raised-cosine bump that deepens the push-off dip (percent gait)."""
TORQUE_CHANGE_FRACTION = 0.15
"""Less/more plantarflexion: the wrist removes/adds this share of the peak normative moment."""
TORQUE_HALF_WIDTH_PCT = 20.0
"""Half-width of the push-off bump in percent stance (ends before toe-off at 100 % stance)."""
TOE_OFF_MOMENT_NM_PER_KG = 0.02
"""Toe-off = first sample after the moment peak where the moment drops below this."""


def read_source(path: Path = SOURCE) -> tuple[list[float], list[float], list[float]]:
    """pct gait, mean ankle angle (deg, dorsiflexion +), mean ankle moment (N·m/kg, plantarflexion +)."""
    pct, angle, moment = [], [], []
    with path.open(newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            pct.append(float(row["pct_gait_cycle"]))
            angle.append(float(row["ankle_angle_deg_mean"]))
            moment.append(float(row["ankle_moment_Nm_per_kg_mean"]))
    return pct, angle, moment


def raised_cosine(x: float, center: float, half_width: float) -> float:
    """1 at the center, 0 beyond ±half_width, smooth (continuous slope) in between."""
    u = (x - center) / half_width
    return 0.5 * (1.0 + math.cos(math.pi * u)) if abs(u) < 1.0 else 0.0


def close_cycle(values: list[float]) -> list[float]:
    """Step 1: set the 0 % and 100 % samples to their mean so the periodic cycle has no jump."""
    end = 0.5 * (values[0] + values[-1])
    return [end, *values[1:-1], end]


def active_ankle(pct: list[float], ankle: list[float]) -> tuple[list[float], float]:
    """Deepen the push-off dip with a raised cosine centred on the normative minimum.

    The depth is found by bisection so that the deepest sample is exactly ACTIVE_PEAK_PLANTARFLEXION_DEG.
    """
    i_min = min(range(len(ankle)), key=lambda i: ankle[i])
    bump = [raised_cosine(p, pct[i_min], ACTIVE_HALF_WIDTH_PCT) for p in pct]
    lo, hi = 0.0, 20.0
    for _ in range(100):
        depth = 0.5 * (lo + hi)
        if min(a - depth * b for a, b in zip(ankle, bump, strict=True)) > ACTIVE_PEAK_PLANTARFLEXION_DEG:
            lo = depth
        else:
            hi = depth
    depth = 0.5 * (lo + hi)
    return [a - depth * b for a, b in zip(ankle, bump, strict=True)], depth


def fmt(value: float) -> str:
    text = f"{value:.4f}"
    return "0.0000" if text == "-0.0000" else text


def write_table(path: Path, x_axis: str, header: list[str], pct: list[float], wrist: list[float]) -> None:
    """Title, the `# x_axis:` line the loader reads, the rest of the header, then the table."""
    lines = [f"# {header[0]}", f"# x_axis: {x_axis}"] + [f"# {h}" if h else "#" for h in header[1:]]
    lines.append("pct,wrist_deg")
    lines += [f"{p:g},{fmt(w)}" for p, w in zip(pct, wrist, strict=True)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8", newline="\n")


def build(out_dir: Path) -> list[Path]:
    gains, device = Gains(), DeviceParams()
    alpha, k_a = gains.alpha, gains.k_a_nm_per_deg
    pct, angle, moment = read_source()
    ankle = close_cycle(angle)
    written: list[Path] = []

    # --- position control (Eq. 1: ankle_des = alpha * wrist), against percent gait -----------------
    passive = [a / alpha for a in ankle]
    path = out_dir / "passive_walking.csv"
    write_table(path, "gait", [
        "passive_walking.csv: desired wrist angle for position control, passive walking.",
        "",
        "pct = percent gait cycle (0 = heel strike); wrist_deg = wrist angle, extension positive.",
        *ATTRIBUTION,
        f"Step 1: normative mean ankle angle; the 0 % and 100 % samples set to their mean ({ankle[0]:.4f} deg).",
        f"Step 2: wrist = ankle / alpha, alpha = {alpha:g} (Gains().alpha), so that alpha*wrist replays",
        f"  the normative ankle: {min(ankle):.1f} to {max(ankle):.1f} deg ankle, "
        f"{min(passive):.1f} to {max(passive):.1f} deg wrist.",
    ], pct, passive)
    written.append(path)

    active, depth = active_ankle(pct, ankle)
    active_wrist = [a / alpha for a in active]
    limit = device.ankle_range_deg / alpha
    assert max(abs(w) for w in active_wrist) <= limit, "active push-off beyond the ankle range"
    i_min = min(range(len(ankle)), key=lambda i: ankle[i])
    path = out_dir / "active_push_off.csv"
    write_table(path, "gait", [
        "active_push_off.csv: desired wrist angle for position control, active push-off.",
        "",
        "pct = percent gait cycle (0 = heel strike); wrist_deg = wrist angle, extension positive.",
        *ATTRIBUTION,
        f"Step 1: normative mean ankle angle; the 0 % and 100 % samples set to their mean ({ankle[0]:.4f} deg).",
        f"Step 2: push-off deepened: minus {depth:.4f} deg times a raised cosine centred at {pct[i_min]:g} %",
        f"  (the normative minimum, {ankle[i_min]:.1f} deg), half-width {ACTIVE_HALF_WIDTH_PCT:g} %, so the",
        f"  ankle reaches {ACTIVE_PEAK_PLANTARFLEXION_DEG:g} deg; elsewhere unchanged.",
        f"Step 3: wrist = ankle / alpha, alpha = {alpha:g} (Gains().alpha); within +/-{limit:g} deg",
        f"  (ankle range +/-{device.ankle_range_deg:g} deg / alpha).",
    ], pct, active_wrist)
    written.append(path)

    # --- torque control (Eq. 3: tau_des = k_s*ankle + k_a*wrist), against percent stance -----------
    i_peak = max(range(len(moment)), key=lambda i: moment[i])
    i_off = next(i for i in range(i_peak, len(moment)) if moment[i] < TOE_OFF_MOMENT_NM_PER_KG)
    toe_off_pct = pct[i_off]
    peak_stance_pct = 100.0 * pct[i_peak] / toe_off_pct
    peak_nm = moment[i_peak] * BODY_MASS_KG
    change_nm = TORQUE_CHANGE_FRACTION * peak_nm
    wrist_amp = change_nm / abs(k_a)
    stance = [float(p) for p in range(101)]
    bump = [raised_cosine(s, peak_stance_pct, TORQUE_HALF_WIDTH_PCT) for s in stance]
    common = [
        "pct = percent stance (0 = heel strike, 100 = toe-off); wrist_deg = wrist angle, extension positive.",
        *ATTRIBUTION,
        f"Step 1: peak normative moment {moment[i_peak]:.4f} N*m/kg at {pct[i_peak]:g} % gait; "
        f"x {BODY_MASS_KG:g} kg = {peak_nm:.1f} N*m.",
        f"Step 2: toe-off at {toe_off_pct:g} % gait (moment below {TOE_OFF_MOMENT_NM_PER_KG:g} N*m/kg), so the "
        f"peak is at {peak_stance_pct:.1f} % stance.",
        f"Step 3: torque change {TORQUE_CHANGE_FRACTION:.0%} of the peak = {change_nm:.2f} N*m; Eq. 3 adds "
        f"k_a*wrist with k_a = {k_a:g} N*m/deg",
        f"  (Gains().k_a_nm_per_deg, negative: wrist flexion adds plantarflexion torque), so the wrist moves "
        f"{wrist_amp:.2f} deg.",
        f"Step 4: that amplitude times a raised cosine centred at {peak_stance_pct:.1f} % stance, half-width "
        f"{TORQUE_HALF_WIDTH_PCT:g} %; 0 elsewhere.",
        "  The baseline torque is k_s*ankle (Eq. 3); this table is only the wrist's share.",
    ]
    for name, sign, what in (("less_plantarflexion.csv", 1.0, "wrist extension removes"),
                             ("more_plantarflexion.csv", -1.0, "wrist flexion adds")):
        path = out_dir / name
        write_table(path, "stance", [
            f"{name}: desired wrist angle for torque control; {what} plantarflexion torque at push-off.",
            "",
            *common,
        ], stance, [sign * wrist_amp * b for b in bump])
        written.append(path)
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT_DIR, help="output folder (default: trajectories/)")
    parser.add_argument("--check", action="store_true", help="compare with the committed files, write nothing")
    args = parser.parse_args(argv)
    if args.check:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            stale = [p.name for p in build(Path(tmp))
                     if not (OUT_DIR / p.name).is_file() or (OUT_DIR / p.name).read_bytes() != p.read_bytes()]
        if stale:
            print(f"out of date: {', '.join(stale)}; run python tools/make_trajectories.py", file=sys.stderr)
            return 1
        print("trajectories are up to date")
        return 0
    args.out.mkdir(parents=True, exist_ok=True)
    for path in build(args.out):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
