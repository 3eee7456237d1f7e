"""Parameters of the rig and the controllers: frozen, documented, validated on construction.

Every field carries its unit in its name. Where a value comes from is stated next to it:
"paper" (Welker et al., Sec. II-III), "datasheet", or "assumption" (our choice, with the reason).

Digit order everywhere in the project: 0 = heel, 1 = lateral toe, 2 = medial toe.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

HEEL, TOE_LAT, TOE_MED = 0, 1, 2
DIGIT_NAMES = ("heel", "toe_lateral", "toe_medial")


class ParameterError(ValueError):
    """A parameter is out of its allowed range; the message names the field and the reason."""


def _require(cls_name: str, field_name: str, ok: bool, why: str) -> None:
    if not ok:
        raise ParameterError(f"{cls_name}.{field_name}: {why}")


def _check_finite(obj: object) -> None:
    for f in fields(obj):  # type: ignore[arg-type]
        v = getattr(obj, f.name)
        if isinstance(v, bool):
            continue
        if isinstance(v, (int, float)) and not math.isfinite(v):
            raise ParameterError(f"{type(obj).__name__}.{f.name}: must be a finite number, got {v!r}")


@dataclass(frozen=True)
class DeviceParams:
    """Constants of the two devices (paper Sec. II)."""

    # --- wrist exoskeleton ---
    wrist_torque_max_nm: float = 1.0
    """Maximum wrist torque at the joint (paper: 1 N·m design target)."""
    wrist_range_deg: float = 75.0
    """Flexion/extension range each way (paper: 75°)."""
    capstan_ratio: float = 27.0
    """Sector pulley / capstan radius ratio (paper: 27)."""
    wrist_encoder_resolution_deg: float = 0.18
    """RM08 encoder resolution (paper / datasheet: 0.18°)."""

    # --- ankle-foot prosthesis emulator ---
    ankle_range_deg: float = 19.0
    """Maximum plantarflexion and dorsiflexion angle (paper: 19°)."""
    toe_torque_max_nm: float = 140.0
    """Maximum ankle torque supplied at the toes, both toes together (paper: 140 N·m)."""
    heel_torque_max_nm: float = 100.0
    """Maximum ankle torque supplied at the heel (paper: 100 N·m)."""
    heel_length_m: float = 0.10
    """Heel digit length, pivot to ground contact (assumption: emulator of Chiu et al. 2020 scale)."""
    toe_length_m: float = 0.18
    """Toe digit length, pivot to ground contact (assumption: emulator of Chiu et al. 2020 scale)."""
    digit_radius_m: float = 0.05
    """r_d: cable pulley radius at each digit (assumption)."""
    motor_drum_radius_m: float = 0.025
    """r_pm: off-board motor drum radius (assumption)."""
    motor_velocity_max_deg_s: float = 2400.0
    """Off-board motor drum velocity limit (assumption: ~400 rpm, Kollmorgen servo through drum)."""
    digit_angle_min_deg: float = 0.0
    """Lowest physically reachable digit angle (digit horizontal; assumption)."""
    digit_angle_max_deg: float = 85.0
    """Highest physically reachable digit angle (assumption)."""
    sample_rate_hz: float = 1000.0
    """Control and sampling rate (paper: 1000 Hz)."""

    def __post_init__(self) -> None:
        _check_finite(self)
        n = type(self).__name__
        for name in ("wrist_torque_max_nm", "wrist_range_deg", "capstan_ratio", "wrist_encoder_resolution_deg",
                     "ankle_range_deg", "toe_torque_max_nm", "heel_torque_max_nm", "heel_length_m",
                     "toe_length_m", "digit_radius_m", "motor_drum_radius_m", "motor_velocity_max_deg_s",
                     "sample_rate_hz"):
            _require(n, name, getattr(self, name) > 0, f"must be positive, got {getattr(self, name)!r}")
        _require(n, "ankle_range_deg", self.ankle_range_deg < 45, "must be below 45° (planar geometry)")
        _require(n, "digit_angle_max_deg", self.digit_angle_max_deg > self.digit_angle_min_deg,
                 "must exceed digit_angle_min_deg")

    @property
    def dt_s(self) -> float:
        return 1.0 / self.sample_rate_hz

    @property
    def digit_torque_max_nm(self) -> tuple[float, float, float]:
        """Per-digit torque limit: heel alone, each toe half of the toes' total."""
        return (self.heel_torque_max_nm, 0.5 * self.toe_torque_max_nm, 0.5 * self.toe_torque_max_nm)

    @property
    def drum_per_digit(self) -> float:
        """Motor drum angle per digit angle, r_d / r_pm (same cable length)."""
        return self.digit_radius_m / self.motor_drum_radius_m


@dataclass(frozen=True)
class Fit:
    """The prosthetist's fit (paper Sec. III-A): two constraints on the three digits."""

    toe_offset_deg: float = 0.0
    """Lateral minus medial toe digit angle, held constant (paper: 'a set offset between the two toes')."""
    height_m: float = 0.08
    """Perpendicular distance from the ankle pivot to the sole line (paper: 'a set overall height')."""
    wrist_side: str = "right"
    """Which wrist wears the exoskeleton (paper: right wrist, left prosthesis)."""

    def __post_init__(self) -> None:
        _check_finite(self)
        n = type(self).__name__
        _require(n, "height_m", self.height_m > 0, f"must be positive, got {self.height_m!r}")
        _require(n, "toe_offset_deg", abs(self.toe_offset_deg) <= 20.0,
                 f"must be within ±20°, got {self.toe_offset_deg!r}")
        _require(n, "wrist_side", self.wrist_side in ("left", "right"),
                 f"must be 'left' or 'right', got {self.wrist_side!r}")

    def validate_against(self, device: DeviceParams) -> None:
        """The height must leave each digit able to reach the sole line over the whole ankle range."""
        limit = min(device.heel_length_m, device.toe_length_m) * 0.95
        _require("Fit", "height_m", self.height_m < limit,
                 f"{self.height_m} m is too tall for digits of {device.heel_length_m} m (heel) and "
                 f"{device.toe_length_m} m (toe); must be below {limit:.3f} m")


WRIST_RATE_MAX_NM_S = 40.0
"""The loosest wrist torque rate limit (N·m/s): 1 N·m, the device's maximum, in 25 ms."""
STALE_TICKS_MAX = 20
"""The most ticks a sensor stream may stand still before the watchdog trips (20 ms at 1 kHz)."""
OVERRUN_LIMIT_MAX_S = 0.005
"""The latest a tick may start before the watchdog trips (s)."""


@dataclass(frozen=True)
class Range:
    """The values a field allows: `low`..`high`, each end closed unless marked open; `message` is what
    a value outside reads (`must be within 0–5 °/N·m`). The one table behind `Gains`' validation, the
    protocol JSON Schema (`teleop schema`) and docs/protocol_reference.md."""

    low: float
    high: float
    message: str
    low_open: bool = False
    high_open: bool = False

    def admits(self, value: float) -> bool:
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below


_TIGHTEN = "(a protocol may only tighten it)"
GAIN_RANGES: dict[str, Range] = {
    "alpha": Range(0.05, 2.0, "must be within 0.05–2.0"),
    "k_c_deg_per_nm": Range(0.0, 5.0, "must be within 0–5 °/N·m"),
    "k_l": Range(0.0, 1.0, "must be within 0–1"),
    "ilc_delay_s": Range(0.0, 0.2, "must be within 0–0.2 s"),
    "ilc_bins": Range(10, 1000, "must be within 10–1000"),
    "k_t": Range(0.0, 0.02, "must be within 0–0.02 (1 N·m per 50 N·m)"),
    "k_s_nm_per_deg": Range(0.0, 20.0, "must be within 0–20 N·m/°"),
    "k_a_nm_per_deg": Range(-5.0, 5.0, "must be within ±5 N·m/°"),
    "k_p_deg_s_per_nm": Range(0.0, 200.0, "must be within 0–200 °/s per N·m", low_open=True),
    "k_w_nm_per_deg": Range(0.0, 0.1, "must be within 0–0.1 N·m/°"),
    "wrist_torque_limit_nm": Range(0.0, math.inf, "must not be negative"),
    # the safety settings may only be tightened: their defaults are the loosest the software allows
    "wrist_torque_rate_max_nm_s": Range(0.0, WRIST_RATE_MAX_NM_S,
                                        f"must be within 0–{WRIST_RATE_MAX_NM_S:g} N·m/s {_TIGHTEN}", low_open=True),
    "ramp_s": Range(0.0, 5.0, "must be within 0–5 s", low_open=True),
    "stale_ticks": Range(1, STALE_TICKS_MAX, f"must be within 1–{STALE_TICKS_MAX} ticks {_TIGHTEN}"),
    "overrun_limit_s": Range(0.0, OVERRUN_LIMIT_MAX_S, f"must be within 0–{OVERRUN_LIMIT_MAX_S:g} s {_TIGHTEN}",
                             low_open=True),
}
"""Gain -> the values it allows (checked by `Gains.__post_init__`; the device bound of
`wrist_torque_limit_nm` by `Gains.validate_against`)."""


@dataclass(frozen=True)
class Gains:
    """Controller gains (paper Table I) and the safety settings (app/core/safety.py)."""

    # position control with torque feedback (Sec. III-A)
    alpha: float = 0.5
    """α: ankle angle per wrist angle (assumption: 38° ankle range over ~75° of wrist)."""
    k_c_deg_per_nm: float = 0.11
    """k_c: model-based cable compensation, motor drum degrees per N·m of digit torque (Eq. 1).
    Default: the nominal cable model 1/(k_cable·r_d·r_pm) for a ~1 m steel Bowden cable of EA ≈ 4e5 N
    (4° of digit stretch at a toe's 70 N·m; see app/devices/sim/params.py), rounded down — on the rig
    it is identified from a static loading test."""
    k_l: float = 0.4
    """k_L: iterative learning gain per stride (Eq. 1); 0 < k_L ≤ 1 for a monotone update."""
    ilc_delay_s: float = 0.02
    """t_delay: the learned correction is applied this far ahead in the gait cycle (Eq. 1)."""
    ilc_bins: int = 100
    """Number of phase bins of the learning table (one per percent gait)."""
    k_t: float = 0.006
    """k_t: wrist torque per ankle torque (Eq. 2): 116 N·m of push-off becomes 0.7 N·m at the wrist."""

    # torque control with a virtual spring (Sec. III-B)
    k_s_nm_per_deg: float = 6.0
    """k_s: baseline ankle spring (Eq. 3); 6 N·m/° gives ~90 N·m at 15° of dorsiflexion."""
    k_a_nm_per_deg: float = -1.5
    """k_a: ankle torque added per wrist degree (Eq. 3). Negative so that wrist flexion (negative angle)
    adds plantarflexion torque (positive), as wrist flexion is plantarflexion in position control (Sec. III)."""
    k_p_deg_s_per_nm: float = 50.0
    """k_p: motor drum velocity per N·m of digit torque error (Eq. 4). With a Bowden cable (17.5 N·m/°
    at the digit) in series with the foot–ground compliance (~3 N·m/°), 50 °/s per N·m closes the torque
    loop with a ~15 ms time constant; tuned on the simulated rig as a lab tunes it on the emulator
    (25 left 13.7 % RMS error on the less-plantarflexion trajectory, 80 starts to ring)."""
    k_w_nm_per_deg: float = 0.02
    """k_w: wrist virtual spring (Eq. 5): 20° of wrist flexion gives 0.4 N·m."""

    # safety
    wrist_torque_limit_nm: float = 1.0
    """Wrist torque saturation, at most the device's maximum (protocols may lower it)."""
    wrist_torque_rate_max_nm_s: float = WRIST_RATE_MAX_NM_S
    """Wrist torque command rate limit."""
    ramp_s: float = 0.5
    """Soft ramp in at trial start and out at stop/abort."""
    stale_ticks: int = STALE_TICKS_MAX
    """A sensor sample counter that does not advance for this many ticks trips the watchdog."""
    overrun_limit_s: float = OVERRUN_LIMIT_MAX_S
    """A control tick later than this trips the watchdog (the loop reports its lateness)."""

    def __post_init__(self) -> None:
        _check_finite(self)
        n = type(self).__name__
        for name, allowed in GAIN_RANGES.items():
            value = getattr(self, name)
            _require(n, name, allowed.admits(value), f"{allowed.message}, got {value!r}")

    def validate_against(self, device: DeviceParams) -> None:
        _require("Gains", "wrist_torque_limit_nm", self.wrist_torque_limit_nm <= device.wrist_torque_max_nm,
                 f"{self.wrist_torque_limit_nm} N·m is above the device's maximum of "
                 f"{device.wrist_torque_max_nm} N·m")


@dataclass(frozen=True)
class GaitParams:
    """Gait-event detection from the heel strain gauge (app/core/gait.py)."""

    heel_on_nm: float = 4.0
    """Heel digit torque above which a heel strike is declared (hysteresis upper threshold): ten times
    the gauge's noise SD (~0.4 N·m), and reached ~10 ms into a ~25 N·m loading response."""
    heel_off_nm: float = 1.5
    """Heel digit torque below which the heel counts as unloaded (re-arms the detector)."""
    toe_off_nm: float = 4.0
    """Total digit torque below which the foot is in swing (toe-off, ends stance)."""
    min_stride_s: float = 0.6
    """No heel strike is accepted sooner than this after the previous one."""
    stride_default_s: float = 1.25
    """Stride time assumed before any stride was measured (paper's speed: 1.1–1.4 s)."""
    stance_default_pct: float = 63.0
    """Stance share of the stride assumed before any was measured (paper: ~62–65 %)."""
    average_strides: int = 5
    """Running averages of stride and stance time over this many strides."""

    def __post_init__(self) -> None:
        _check_finite(self)
        n = type(self).__name__
        _require(n, "heel_off_nm", 0.0 <= self.heel_off_nm < self.heel_on_nm,
                 "must be non-negative and below heel_on_nm (hysteresis)")
        _require(n, "min_stride_s", 0.2 <= self.min_stride_s <= 2.0, "must be within 0.2–2 s")
        _require(n, "stride_default_s", self.stride_default_s > self.min_stride_s, "must exceed min_stride_s")
        _require(n, "stance_default_pct", 30.0 <= self.stance_default_pct <= 90.0, "must be within 30–90 %")
        _require(n, "average_strides", self.average_strides >= 1, "must be at least 1")
