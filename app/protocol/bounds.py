"""Physically possible ranges of the device's constants and limits (rig files' and protocols' `device:`).

`DeviceParams` (app/core/params.py) only asks for positive numbers; these ranges catch values no
wrist exoskeleton or ankle-foot prosthesis emulator of the paper's kind can have (a 1 nm heel, a
1 km drum, 1 GHz sampling), which would otherwise pass `validate` and fail — or misbehave — in `run`.
Each range is wide around the paper's values (Sec. II) so a real lab's rig always fits.
"""

from __future__ import annotations

DEVICE_BOUNDS: dict[str, tuple[float, float, str]] = {
    "wrist_torque_max_nm": (0.01, 10.0, "N·m (the paper's exoskeleton: 1)"),
    "wrist_range_deg": (1.0, 90.0, "° each way (a wrist flexes about 75°)"),
    "capstan_ratio": (1.0, 200.0, "(the paper's capstan: 27)"),
    "wrist_encoder_resolution_deg": (0.0001, 2.0, "° (the paper's encoder: 0.18)"),
    "ankle_range_deg": (1.0, 44.0, "° (the paper's emulator: 19)"),
    "toe_torque_max_nm": (1.0, 500.0, "N·m (the paper's emulator: 140)"),
    "heel_torque_max_nm": (1.0, 500.0, "N·m (the paper's emulator: 100)"),
    "heel_length_m": (0.02, 0.5, "m (the emulator's heel: 0.10)"),
    "toe_length_m": (0.02, 0.5, "m (the emulator's toe: 0.18)"),
    "digit_radius_m": (0.005, 0.3, "m (the emulator's digit pulley: 0.05)"),
    "motor_drum_radius_m": (0.002, 0.3, "m (the emulator's motor drum: 0.025)"),
    "motor_velocity_max_deg_s": (1.0, 20_000.0, "°/s (the emulator's drums: 2400)"),
    "digit_angle_min_deg": (-90.0, 90.0, "° (the emulator: 0)"),
    "digit_angle_max_deg": (-90.0, 90.0, "° (the emulator: 85)"),
    "sample_rate_hz": (100.0, 10_000.0, "Hz (the paper's loop: 1000)"),
}
"""field -> (lowest, highest, unit and the paper's value)."""


def out_of_bounds(key: str, value: float) -> str | None:
    """The message for a value outside its physical range, or None."""
    bounds = DEVICE_BOUNDS.get(key)
    if bounds is None or bounds[0] <= value <= bounds[1]:
        return None
    low, high, unit = bounds
    return f"{value:g} is not physically possible here; allowed: {low:g} to {high:g} {unit}"
