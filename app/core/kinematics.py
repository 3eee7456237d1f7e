"""Kinematics of the teleoperation chain (paper Sec. III-A, Fig. 4).

wrist → ankle:  θ_ankle = α · θ_wrist, clamped to the ankle range.

The controller's hot path (app/core/laws/) calls these very functions: `wrist_to_ankle_deg`,
`clamp_ankle_deg`, `ankle_to_digits_closed_deg`, `sole_angle_deg`, `ankle_torque_from_digits` and
`digit_torques_from_ankle`; their tests are the tests of what runs. Each keeps the operation order of
the hot path, so a run is the same to the last bit whichever way a value is reached.

ankle → digits: an explicit planar (sagittal) geometry. In the shank frame, x points forward and y up,
with the origin O at the common digit pivot (the emulator's ankle axis). Each digit is a rigid link
from O to its ground-contact point:

    heel tip  = (−L_h·cos ψ_h, −L_h·sin ψ_h)
    toe tip   = (+L_t·cos ψ_t, −L_t·sin ψ_t)

where ψ is the *digit angle*: the digit's angle below the frame's horizontal, so a larger digit angle
moves the tip down (the cable reels in, Fig. 4A). The sole is the line through the heel tip and the
(sagittal) toe tip. The ankle angle θ is the sole's angle to the frame's x axis, positive when the
toe is higher than the heel: with the sole flat on the ground, the shank is then tilted forward,
which is dorsiflexion. The prosthetist's fit fixes (1) the height h, the perpendicular distance
from O to the sole line, and (2) the toe offset, the lateral toe's angle minus the medial toe's;
the sagittal toe angle is their mean.

Inverse map (θ, h) → ψ: the sole line is {F + s·d}, with d = (cos θ, sin θ), n = (−sin θ, cos θ) and
F = −h·n (the foot of the perpendicular from O). A digit of length L meets it at s = ∓√(L² − h²)
(heel behind, toe ahead). Forward map ψ → (θ, h): the line through the two tips.

digit ↔ motor drum: the same cable length r_d·Δψ = r_pm·Δθ_pm, so
θ_pm = θ_pm0 + (r_d / r_pm)·(ψ − ψ0) about the calibration pose (ψ0, θ_pm0).

ankle torque ↔ digit torques: all digits pivot at O, so the ground's moment about O is the sum of
the digit torques, toes plantarflexing and the heel dorsiflexing:
τ_ankle = τ_toe_lat + τ_toe_med − τ_heel (plantarflexion positive).
"""

from __future__ import annotations

import math

from app.core.params import DeviceParams, Fit
from app.core.samples import Triple

_RAD = math.pi / 180.0
_DEG = 180.0 / math.pi


def clamp_ankle_deg(ankle_deg: float, ankle_range_deg: float) -> float:
    """A desired ankle angle held within ±ankle_range_deg (NaN stays NaN)."""
    if ankle_deg > ankle_range_deg:
        return ankle_range_deg
    if ankle_deg < -ankle_range_deg:
        return -ankle_range_deg
    return ankle_deg


def wrist_to_ankle_deg(wrist_deg: float, alpha: float, ankle_range_deg: float) -> float:
    """θ_ankle_des = α·θ_wrist, clamped to ±ankle_range_deg (wrist extension → dorsiflexion; the
    position control's input, paper Sec. III-A)."""
    return clamp_ankle_deg(alpha * wrist_deg, ankle_range_deg)


def ankle_to_digits_deg(ankle_deg: float, height_m: float, toe_offset_deg: float,
                        heel_length_m: float, toe_length_m: float) -> Triple:
    """Inverse map: ankle angle and fit → (heel, lateral toe, medial toe) digit angles in degrees."""
    th = ankle_deg * _RAD
    c, s = math.cos(th), math.sin(th)
    # foot of the perpendicular F = -h·n, n = (-sin θ, cos θ)
    fx, fy = height_m * s, -height_m * c
    sh = -math.sqrt(heel_length_m * heel_length_m - height_m * height_m)
    st = math.sqrt(toe_length_m * toe_length_m - height_m * height_m)
    hx, hy = fx + sh * c, fy + sh * s
    tx, ty = fx + st * c, fy + st * s
    psi_h = math.atan2(-hy, -hx) * _DEG
    psi_t = math.atan2(-ty, tx) * _DEG
    half = 0.5 * toe_offset_deg
    return (psi_h, psi_t + half, psi_t - half)


def digits_to_ankle_deg(digits_deg: Triple, heel_length_m: float, toe_length_m: float) -> tuple[float, float, float]:
    """Forward map: digit angles → (ankle angle in degrees, height in m, toe offset in degrees)."""
    psi_h = digits_deg[0] * _RAD
    psi_t = 0.5 * (digits_deg[1] + digits_deg[2]) * _RAD
    hx, hy = -heel_length_m * math.cos(psi_h), -heel_length_m * math.sin(psi_h)
    tx, ty = toe_length_m * math.cos(psi_t), -toe_length_m * math.sin(psi_t)
    dx, dy = tx - hx, ty - hy
    theta = math.atan2(dy, dx)
    # distance from O to the line through the tips: |cross(d, h_tip)| / |d|
    height = abs(dx * hy - dy * hx) / math.hypot(dx, dy)
    return theta * _DEG, height, digits_deg[1] - digits_deg[2]


def neutral_digit_angles_deg(height_m: float, heel_length_m: float, toe_length_m: float) -> tuple[float, float]:
    """(β_h, β_t) = (asin(h/L_h), asin(h/L_t)): the heel and sagittal toe digit angles at ankle 0°.

    Because every digit pivots at O and the sole line keeps its distance h from O, the inverse map is
    exactly affine: ψ_h = β_h + θ and ψ_t = β_t − θ (each tip stays at the same angle to the line's
    perpendicular while the line turns by θ). `ankle_to_digits_deg` builds it geometrically; the
    controller uses the closed form `ankle_to_digits_closed_deg` on the hot path, and a test holds the
    two equal.
    """
    return math.degrees(math.asin(height_m / heel_length_m)), math.degrees(math.asin(height_m / toe_length_m))


def ankle_to_digits_closed_deg(ankle_deg: float, heel_neutral_deg: float, toe_neutral_deg: float,
                               toe_offset_deg: float) -> Triple:
    """The inverse map in closed form, given the neutral angles (β_h, β_t) of `neutral_digit_angles_deg`:
    (heel, lateral toe, medial toe) = (β_h + θ, β_t − θ + offset/2, β_t − θ − offset/2)."""
    toe_deg = toe_neutral_deg - ankle_deg
    half_offset_deg = 0.5 * toe_offset_deg
    return (heel_neutral_deg + ankle_deg, toe_deg + half_offset_deg, toe_deg - half_offset_deg)


def sole_angle_deg(digits_deg: Triple, heel_length_m: float, toe_length_m: float) -> float:
    """The ankle angle alone of `digits_to_ankle_deg` (the hot path needs no height)."""
    psi_h = digits_deg[0] * _RAD
    psi_t = 0.5 * (digits_deg[1] + digits_deg[2]) * _RAD
    return _DEG * math.atan2(heel_length_m * math.sin(psi_h) - toe_length_m * math.sin(psi_t),
                             toe_length_m * math.cos(psi_t) + heel_length_m * math.cos(psi_h))


def ankle_to_digits(ankle_deg: float, fit: Fit, device: DeviceParams) -> Triple:
    """`ankle_to_digits_deg` with the fit and the device's digit lengths."""
    return ankle_to_digits_deg(ankle_deg, fit.height_m, fit.toe_offset_deg, device.heel_length_m, device.toe_length_m)


def digits_to_ankle(digits_deg: Triple, device: DeviceParams) -> float:
    """Measured ankle angle from the three digit encoders."""
    return digits_to_ankle_deg(digits_deg, device.heel_length_m, device.toe_length_m)[0]


def digit_to_motor_deg(digit_deg: float, digit0_deg: float, motor0_deg: float, drum_per_digit: float) -> float:
    """Motor drum angle that gives this digit angle with an unstretched cable: θ_pm = θ_pm0 + (r_d/r_pm)(ψ − ψ0)."""
    return motor0_deg + drum_per_digit * (digit_deg - digit0_deg)


def motor_to_digit_deg(motor_deg: float, digit0_deg: float, motor0_deg: float, drum_per_digit: float) -> float:
    """Digit angle that a motor drum angle gives with an unstretched cable (inverse of `digit_to_motor_deg`)."""
    return digit0_deg + (motor_deg - motor0_deg) / drum_per_digit


def ankle_torque_from_digits(digit_torque_nm: Triple) -> float:
    """τ_ankle = τ_toe_lat + τ_toe_med − τ_heel (plantarflexion positive)."""
    return digit_torque_nm[1] + digit_torque_nm[2] - digit_torque_nm[0]


def digit_torques_from_ankle(ankle_torque_nm: float) -> Triple:
    """Desired digit torques for a desired ankle torque: toes share plantarflexion equally, the heel
    takes dorsiflexion (paper Sec. III-B: τ_p T^τ_d). The map is exact: `ankle_torque_from_digits`
    of the result gives the input back."""
    if ankle_torque_nm >= 0.0:
        half = 0.5 * ankle_torque_nm
        return (0.0, half, half)
    return (-ankle_torque_nm, 0.0, 0.0)
