"""Parameters of the simulated rig's encoders and strain gauges (units in the names; sources in the docstrings)."""

from __future__ import annotations

from dataclasses import dataclass

from app.devices.sim.param_checks import _check, _require

GAUGE_GAIN_FIELDS: tuple[str, str, str] = ("strain_gauge_gain_heel", "strain_gauge_gain_lateral",
                                           "strain_gauge_gain_medial")
"""The fixed per-digit gauge gains of `SensorSimParams`, in digit order (heel, lateral toe, medial toe)."""


@dataclass(frozen=True)
class SensorSimParams:
    """Encoders and strain gauges."""

    digit_encoder_resolution_deg: float = 0.18
    """Digit encoders (paper Sec. IV-B: RM08 on each digit, 0.18°)."""
    motor_encoder_resolution_deg: float = 360.0 / 8192.0
    """Motor drum encoders (assumption: 2048-line incremental encoder on the Kollmorgen servo, ×4)."""
    strain_gauge_noise_sd_nm: float = 0.4
    """White noise of each digit strain gauge (assumed range: 0.3–0.6 N·m; bridge amplifier noise)."""
    strain_gauge_resolution_nm: float = 0.05
    """Quantization of the strain-gauge reading (assumed; ADC step)."""
    strain_gauge_gain_error_sd: float = 0.06
    """SD of each gauge's calibration gain error, drawn once per seed (assumption: a calibration with
    known weights on a lever whose effective length is known to a few millimetres of 5–18 cm)."""
    strain_gauge_gain_error_max: float = 0.15
    """Clip of that gain error (assumption)."""
    strain_gauge_offset_sd_nm: float = 0.2
    """SD of each gauge's residual zero offset after taring, drawn once per seed (assumption)."""
    strain_gauge_hysteresis_fraction: float = 0.165
    """η: load-proportional hysteresis of each gauge's reading, a play operator of half-width η·τ: on
    loading the gauge reads up to η·τ low, on unloading up to η·τ high (the bonded gauge's and the
    digit structure's hysteresis, and the share of the load the digit's pivot and cable anchor carry
    by friction, which reverses with the direction of loading). Zero at zero load, so the heel-strike
    and toe-off thresholds still work. The one calibrated gauge value: the paper does not break its
    1.7 N·m down; with the gain error above it is sized so that the benchtop accuracy test (Sec. IV-A,
    known torques 0–15 N·m) gives ≈ 1.7 N·m RMS (√(0.4² + 0.2² + 0.3² + (0.06·9.1)² + (η·9.1)²), 9.1 N·m
    the RMS of the test's torques; see docs/simulation.md for the measured figures). Bounded above by the
    benchtop torque response: the hysteresis lags the torque loop (η 0.17 with k_p 14 lagged 81° at 10 Hz)."""
    strain_gauge_drift_sd_nm: float = 0.3
    """Stationary SD of each gauge's slow zero drift (Ornstein–Uhlenbeck, from 0 at taring): the
    bridge's thermal drift as the digit warms and cools (assumption; a drift near the 1.5 N·m
    re-arming threshold of heel-strike detection would break gait detection, which the paper's rig did not)."""
    strain_gauge_drift_tau_s: float = 30.0
    """Correlation time of that drift (assumption: thermal, tens of seconds)."""
    strain_gauge_gain_heel: float | None = None
    """The heel gauge's gain factor (reading per N·m of true load, ~1.0), fixed: a rig file's value
    identified on the benchtop accuracy test (Sec. IV-A) replaces the per-seed draw of
    `strain_gauge_gain_error_sd`. None: drawn per seed (the draw still consumes its random numbers, so
    every other stream of the seed is unchanged). Allowed 0.5–1.5."""
    strain_gauge_gain_lateral: float | None = None
    """The lateral toe gauge's gain factor, fixed (as `strain_gauge_gain_heel`); None: drawn per seed."""
    strain_gauge_gain_medial: float | None = None
    """The medial toe gauge's gain factor, fixed (as `strain_gauge_gain_heel`); None: drawn per seed."""

    def fixed_gauge_gains(self) -> tuple[float | None, float | None, float | None]:
        """(heel, lateral toe, medial toe): each fixed gain factor, or None where it is drawn per seed."""
        return (self.strain_gauge_gain_heel, self.strain_gauge_gain_lateral, self.strain_gauge_gain_medial)

    def __post_init__(self) -> None:
        _check(self)
        for name in ("digit_encoder_resolution_deg", "motor_encoder_resolution_deg", "strain_gauge_resolution_nm"):
            _require(self, name, getattr(self, name) > 0, "must be positive")
        _require(self, "strain_gauge_gain_error_max", self.strain_gauge_gain_error_max <= 0.2, "must be within 0–0.2")
        _require(self, "strain_gauge_drift_tau_s", self.strain_gauge_drift_tau_s > 0.0, "must be positive")
        _require(self, "strain_gauge_hysteresis_fraction", self.strain_gauge_hysteresis_fraction < 0.5,
                 "must be within 0–0.5")
        for name in GAUGE_GAIN_FIELDS:
            gain = getattr(self, name)
            _require(self, name, gain is None or (not isinstance(gain, bool) and 0.5 <= gain <= 1.5),
                     "must be a gain factor within 0.5–1.5 (about 1.0), or null to draw it per seed")
