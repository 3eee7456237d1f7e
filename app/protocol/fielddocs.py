"""What each `gains:` and `device:` field means and its unit, for the generated documentation
(docs/protocol_reference.md, the tables of docs/protocols.md) and the descriptions of the protocol
JSON Schema (`teleop schema`). Their built-in values come from `Gains`/`DeviceParams`, their ranges
from `GAIN_RANGES` (app/core/params.py) and `DEVICE_BOUNDS` (app/protocol/bounds.py).
"""

from __future__ import annotations

from typing import NamedTuple

from app.protocol.benchchecks import RAMP_MAX_S


class FieldDoc(NamedTuple):
    unit: str
    meaning: str
    equation: str = ""
    """The paper's equation the field belongs to (`Eq. 3`), or `safety`."""


GAIN_DOCS: dict[str, FieldDoc] = {
    'alpha': FieldDoc('° ankle per ° wrist', 'position mode: ankle angle per wrist angle', 'Eq. 1 (desired ankle angle α·θ_wrist)'),
    'k_c_deg_per_nm': FieldDoc('° of motor drum per N·m', 'model-based cable-stretch compensation, drum degrees per N·m of digit torque', 'Eq. 1'),
    'k_l': FieldDoc('— (per stride)', 'iterative learning gain k_L', 'Eq. 1'),
    'ilc_delay_s': FieldDoc('s', 't_delay: the learned correction is applied this far ahead in the gait cycle', 'Eq. 1'),
    'ilc_bins': FieldDoc('bins (whole number)', 'phase bins of the learning table (100: one per percent gait)', 'Eq. 1'),
    'k_t': FieldDoc('N·m wrist per N·m ankle', 'haptic feedback in position mode: 116 N·m of push-off becomes 0.7 N·m at the wrist', 'Eq. 2'),
    'k_s_nm_per_deg': FieldDoc('N·m/°', 'torque mode: the baseline ankle spring k_s', 'Eq. 3'),
    'k_a_nm_per_deg': FieldDoc('N·m/°', 'torque mode: ankle torque added per wrist degree k_a (negative: wrist flexion adds plantarflexion torque)', 'Eq. 3'),
    'k_p_deg_s_per_nm': FieldDoc('(°/s) per N·m', 'torque mode: drum velocity per N·m of digit torque error', 'Eq. 4'),
    'k_w_nm_per_deg': FieldDoc('N·m/°', 'torque mode haptics: the wrist virtual spring k_w', 'Eq. 5'),
    'wrist_torque_limit_nm': FieldDoc('N·m', 'wrist torque saturation', 'safety'),
    'wrist_torque_rate_max_nm_s': FieldDoc('N·m/s', 'wrist torque command rate limit', 'safety'),
    'ramp_s': FieldDoc('s', "soft ramp in at the trial's start and out at its end, stop or abort", 'safety'),
    'stale_ticks': FieldDoc('ticks (whole number)', 'a sensor sample counter that does not advance this many ticks trips the watchdog', 'safety'),
    'overrun_limit_s': FieldDoc('s', 'a control tick later than this trips the watchdog', 'safety'),
}
DEVICE_DOCS: dict[str, FieldDoc] = {
    'wrist_torque_max_nm': FieldDoc('N·m', 'maximum wrist torque at the joint'),
    'wrist_range_deg': FieldDoc('° each way', 'wrist flexion/extension range, against which every wrist target is checked'),
    'ankle_range_deg': FieldDoc('° each way', 'maximum plantarflexion and dorsiflexion angle (below 45°)'),
    'toe_torque_max_nm': FieldDoc('N·m', 'maximum ankle torque at the toes, both toes together'),
    'heel_torque_max_nm': FieldDoc('N·m', 'maximum ankle torque at the heel'),
    'motor_velocity_max_deg_s': FieldDoc('°/s', 'off-board motor drum velocity limit'),
    'capstan_ratio': FieldDoc('—', 'sector pulley / capstan radius ratio'),
    'wrist_encoder_resolution_deg': FieldDoc('°', 'wrist encoder resolution'),
    'heel_length_m': FieldDoc('m', 'heel digit length, pivot to ground contact'),
    'toe_length_m': FieldDoc('m', 'toe digit length, pivot to ground contact'),
    'digit_radius_m': FieldDoc('m', 'r_d, cable pulley radius at each digit'),
    'motor_drum_radius_m': FieldDoc('m', 'r_pm, off-board motor drum radius'),
    'digit_angle_min_deg': FieldDoc('°', 'lowest reachable digit angle'),
    'digit_angle_max_deg': FieldDoc('°', 'highest reachable digit angle'),
    'sample_rate_hz': FieldDoc('Hz', 'control and sampling rate'),
}

GAIN_NOTES: dict[str, str] = {
    "wrist_torque_limit_nm": "and ≤ the device's `wrist_torque_max_nm`",
    "wrist_torque_rate_max_nm_s": "(only tightened)",
    "ramp_s": f"(benchtop: at most {RAMP_MAX_S:g})",
    "stale_ticks": "(only tightened)",
    "overrun_limit_s": "(only tightened)",
}
"""What a gain's range alone does not say: checks after merging, and which only tighten."""
