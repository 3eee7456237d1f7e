"""Parameters of the simulated rig: prosthesis emulator, walker, postures, wrist + participant, sensors.

Every field carries its unit in its name and says where its value comes from: "paper" (Welker et
al.), "datasheet", "literature" (with the source), "assumed range" (a plausible range chosen when the simulator was specified, not yet identified on a bench), or
"assumption" (our choice, with the physical reasoning). Values are chosen to be physically plausible,
not tuned to make a controller look good. The one calibrated value is the participant's motor noise
(`WristSimParams.motor_noise_sd_deg`), sized to the paper's measured 1.55° wrist RMS after training.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from app.core.params import DeviceParams
from app.devices.sim.param_checks import _check, _require
from app.devices.sim.sensor_params import SensorSimParams

__all__ = ["GaitSimParams", "PostureSimParams", "ProsthesisSimParams", "SensorSimParams", "SimParams",
           "WristSimParams", "cable_compensation_deg_per_nm"]


@dataclass(frozen=True)
class ProsthesisSimParams:
    """Off-board motor servos, Bowden cables and digits of the emulator."""

    servo_natural_frequency_hz: float = 60.0
    """Closed position loop of each off-board motor drum (Kollmorgen servo and drive, paper Sec. II-B)
    as a 2nd-order system. Derived from [37] (Chiu, Voloshina & Collins 2020, the paper's ref. [37]:
    this emulator's digits close Eq. 4's torque loop, in a rigid frame, with a 33 Hz bandwidth and a
    19 ms 90 % rise time). An inner loop must be faster than the loop it serves; the usual cascade
    rule is ≥ 2× the outer bandwidth, so ≥ 2 × 33 ≈ 60 Hz (an AC servo drive's velocity loop, closed
    in the drive at kHz rates, is faster still). Check, not fitted: with 60 Hz and the gain of the
    19 ms rise (k_p 14, protocols/benchtop_ankle_torque.yaml) the simulated frame gives a −3 dB torque
    bandwidth of ≈ 29 Hz and 150° of lag at ≈ 36 Hz ([37]: 33 Hz), where a 30 Hz drive (k_p 15)
    made the loop resonant (+4.5 dB at 20 Hz, 150° of lag by ≈ 23 Hz). Mid-air (Sec. IV-B,
    Fig. 5B: position bandwidth > 10 Hz): 60 Hz with ζ = 0.7 lags 13.5° at 10 Hz, −3 dB near 60 Hz."""
    servo_damping_ratio: float = 0.7
    """ζ of the motor position loop (assumption: a PD loop tuned for little overshoot)."""
    cable_stiffness_n_per_m: float = 4.0e5
    """Axial stiffness of one Bowden cable, drum to digit. Assumption: the axial stiffness of about 1 m
    of 3 mm 7×19 steel rope (metallic area ≈ 4 mm², rope modulus ≈ 100 GPa → EA ≈ 4e5 N) with a stiff
    conduit. At the digit pulley (r_d = 5 cm) that is k·r_d² = 1000 N·m/rad = 17.5 N·m/°, so each
    toe's maximum of 70 N·m stretches the cable by 4.0° of digit angle (assumed range: 3–5°)."""
    bowden_play_deg: float = 0.4
    """Full width of the friction/backlash band of a Bowden drive with a slack cable, in digit degrees
    (assumed range: 0.3–0.6°; the cable's freedom across the conduit liner's clearance in its bends and the
    seating of the cable ends and conduit ferrules, assumption). It closes under tension:
    `bowden_play_taut_nm`."""
    bowden_play_taut_nm: float = 5.0
    """Cable torque at the digit (tension × r_d) at which the play is fully taken up; below it the
    band's play part shrinks linearly, w_play = (play/2)·max(0, 1 − τ/τ_taut). Physics: a loaded
    Bowden cable is pulled onto the inside of every bend of its conduit and pulls the conduit's
    ferrules and its own end fittings home into their stops, so the slack is gone; what stays is the
    conduit's friction (`bowden_capstan_mu_beta`). Assumption for the value: the lateral clearance is
    taken up by a few newtons, the seating of ferrules held by the routing clamps' friction needs tens
    of newtons: 100 N of tension, 5 N·m at r_d = 5 cm (≈ 2 % of a 3 mm 7×19 rope's ≈ 5 kN breaking
    load, 7 % of a toe's 70 N·m), above the 2 N·m of a light return spring (benchtop_params.py), which
    keeps a cable from going slack without seating it. Sensitivity (simulated frame test, 1–10 Hz,
    k_p 14, seed 1): any value from 0.5 to 10 N·m gives the same response within 0.1 dB and 5° (lag
    at 10 Hz 41–46°); 20 N·m leaves play at the sines' 5 N·m troughs: +0.9 dB, 53° at 10 Hz."""
    bowden_capstan_mu_beta: float = 0.1
    """μ·β of the conduit (friction coefficient times total bend angle, capstan law T₂ = T₁·e^{±μβ}).
    Assumption: PTFE-lined conduit μ ≈ 0.05–0.1 over ≈ 90–120° of bends. Widens the hysteresis band by
    ±μβ·τ/k at the digit: ±0.33° at a toe's 58 N·m walking peak, ±0.03–0.09° over the benchtop frame
    test's 5–15 N·m."""

    bowden_mu_routing: float = 0.05
    """μ of the conduit's liner for the bends that the leg adds through the gait cycle: the conduits run
    down thigh and shank, so knee flexion adds its angle to the bends, μβ(φ) = bowden_capstan_mu_beta +
    μ·knee(φ) (knee flexion curve: loads.KNEE_FLEXION_DEG, literature shape). Assumption: PTFE liner,
    μ ≈ 0.05 (the same liner as above). Seated (knee at 90°) μβ = 0.18; walking stance 0.10–0.12."""
    digit_dynamics: bool = True
    """The digits' inertia against their cables and a stiff, damped ground contact (prosthesis.py);
    False: quasi-static digits (the earlier model, for comparisons)."""
    contact_pad_stiffness_n_per_m: float = 2.0e5
    """Stiffness of what a digit's tip stands on: the sole or tread under the tip on the treadmill belt,
    200 N/mm. Assumption of the order shoe heels and rubber soles have under the loads of walking
    (shod heel regions deform a few mm under 0.5–1 kN: ~100–300 N/mm, e.g. Aerts & De Clercq 1993,
    J. Sports Sci. 11:449; the instrumented treadmill's belt on its deck is far stiffer and in
    series, neglected). At the tips' levers (heel 6 cm, toes 16 cm) 9.4 and 68 N·m/°, stiffer than
    the 3 N·m/° ground of the limb and socket it is in series with (GaitSimParams.ground_stiffness)."""
    contact_pad_energy_loss_fraction: float = 0.35
    """Share of the impact energy the pad dissipates (a drop test's 1 − e², e the restitution).
    Assumption: shoe midsoles and heel pads dissipate ~20–50 % in impact tests (heel pad in vivo
    ~20–30 %, Aerts et al. 1995, J. Biomech. 28:1299); damping ratio of the digit-on-pad mode
    ζ = −ln e/√(π² + ln² e) = 0.068. A drop test of a digit onto the belt identifies both values."""
    digit_substeps: int = 4
    """Sub-steps per tick of a digit in contact (prosthesis.py), for the semi-implicit step (stable for
    ω·h < 2): walking, the heel's mode (≈ 300 Hz, cable and limb) at ω·h ≈ 0.5; on the rigid benchtop
    frame the heel's ≈ 630 Hz at ω·h ≈ 1.0 (a few % frequency error)."""
    cable_bedding_stretch_deg: float = 0.3
    """Nonlinear cable: the extra stretch, in digit degrees, of a rope's strands bedding into each other
    at low tension, s(τ) = s_b·(1 − e^{−τ/τ_b}) on top of the linear τ/k (stranded rope stiffens with
    load). Assumption: 0.26 mm over ~1 m of seated 7×19 rope (0.03 % strain, a tenth of a new rope's
    constructional stretch); 0.5° made the benchtop torque loop lag 8° more at 10 Hz. Unknown to the
    controller; the loaded-cable benchtop test sees it."""
    cable_bedding_torque_nm: float = 10.0
    """τ_b: the digit torque over which the bedding stretch is taken up (assumption: ~200 N of tension)."""
    drive_static_compliance_deg_per_nm: float = 0.004
    """Finite drive stiffness at DC: drum degrees lost per N·m of digit torque (drum shaft torsion, the
    coupling, the cable's wrap on the drum). Assumption: 0.3° of drum under a toe's 70 N·m (1400 N of
    tension, 35 N·m at the 2.5 cm drum). Unknown to the controller; the loaded-cable test measures it
    together with the cable (it is part of what k_c must compensate)."""
    drive_dynamic_compliance_deg_per_nm: float = 0.01
    """Load-dependent servo error: the drive's position loop (PI) yields under a *changing* load until
    its integrator catches up, δ = C_d·(τ − τ_lp), τ_lp the load low-passed over `drive_integral_s`.
    Assumption: 0.7° of drum lost at the onset of a toe's 70 N·m push-off (a proportional stiffness
    of 50 N·m/° at the drum). Not compensated by k_c (zero at DC; the benchtop's slow steps miss it).
    Bounded by the benchtop torque response (0.02 lagged it 7° more at 10 Hz)."""
    drive_integral_s: float = 0.1
    """Time constant with which the drive's integral action removes that error (assumption)."""

    def __post_init__(self) -> None:
        _check(self)
        _require(self, "cable_bedding_torque_nm", self.cable_bedding_torque_nm > 0.0, "must be positive")
        _require(self, "drive_integral_s", self.drive_integral_s > 0.0, "must be positive")
        _require(self, "contact_pad_stiffness_n_per_m", self.contact_pad_stiffness_n_per_m >= 5e4,
                 "must be at least 5e4 N/m (stiffer at the heel's 6 cm lever than the 3 N·m/° ground it is part of)")
        _require(self, "contact_pad_energy_loss_fraction", self.contact_pad_energy_loss_fraction < 0.95,
                 "must be within 0–0.95")
        _require(self, "digit_substeps", 1 <= self.digit_substeps <= 50, "must be within 1–50")
        _require(self, "servo_natural_frequency_hz", 1.0 <= self.servo_natural_frequency_hz <= 150.0,
                 "must be within 1–150 Hz (the 1 kHz step resolves it)")
        _require(self, "servo_damping_ratio", 0.05 <= self.servo_damping_ratio <= 3.0, "must be within 0.05–3")
        _require(self, "cable_stiffness_n_per_m", self.cable_stiffness_n_per_m >= 1e3, "must be at least 1e3 N/m")
        _require(self, "bowden_play_deg", self.bowden_play_deg <= 5.0, "must be within 0–5°")
        _require(self, "bowden_play_taut_nm", self.bowden_play_taut_nm > 0.0, "must be positive")
        _require(self, "bowden_capstan_mu_beta", self.bowden_capstan_mu_beta <= 1.0, "must be within 0–1")

    def contact_pad_damping_ratio(self) -> float:
        """ζ of the digit-on-pad mode from the pad's impact energy loss: e = √(1 − loss)."""
        e = math.sqrt(1.0 - self.contact_pad_energy_loss_fraction)
        return -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)

    def digit_stiffness_nm_per_deg(self, device: DeviceParams) -> float:
        """Cable stiffness as seen at the digit: k·r_d², in N·m per degree of digit angle."""
        return self.cable_stiffness_n_per_m * device.digit_radius_m ** 2 * math.pi / 180.0


def cable_compensation_deg_per_nm(prosthesis: ProsthesisSimParams, device: DeviceParams) -> float:
    """k_c of Eq. 1 for this cable model: motor drum degrees per N·m of digit torque,
    (r_d/r_pm) / (k·r_d²) = 1 / (k·r_d·r_pm), in degrees (0.115 °/N·m with the defaults)."""
    return device.drum_per_digit / prosthesis.digit_stiffness_nm_per_deg(device)


@dataclass(frozen=True)
class GaitSimParams:
    """The treadmill walker: stride timing and the ground loads on the digits during walking."""

    body_mass_kg: float = 80.0
    """Participant's body mass (assumed; the paper does not report it)."""
    treadmill_speed_m_s: float = 0.9
    """Treadmill speed (paper Sec. V-A: self-selected 0.8–1.0 m/s). Used for the reported stride length."""
    stride_time_mean_s: float = 1.2
    """Mean stride time (assumed; 1.1–1.4 s at 0.8–1.0 m/s; 1.08 m strides at 0.9 m/s)."""
    stride_time_cv: float = 0.02
    """Stride-to-stride white variability, SD/mean (literature: 1.5–3 % in healthy adults,
    Hausdorff et al. 1995; assumed range: 2–3 %)."""
    stride_drift_sd: float = 0.015
    """SD of the slow drift of the stride time, as a fraction of the mean (assumption: stride times
    wander by a few percent over tens of strides, the long-range correlations of Hausdorff et al.)."""
    stride_drift_strides: float = 30.0
    """Correlation length of that drift in strides (AR(1) per stride; assumption: ~35 s)."""
    stance_fraction_mean: float = 0.63
    """Stance share of the stride (paper: ~62–65 % at 0.8–1.0 m/s)."""
    stance_fraction_sd: float = 0.007
    """Stride-to-stride SD of the stance fraction (assumption: ±0.7 percentage points)."""
    stance_fraction_min: float = 0.60
    """Lower clip of a stride's stance fraction (assumption: keeps rare draws physiological)."""
    stance_fraction_max: float = 0.66
    """Upper clip of a stride's stance fraction (assumption)."""
    normative_toe_off_pct: float = 64.5
    """Percent gait at which the normative moment curve ends its stance: the sim's stance is mapped
    onto 0 … this (data README: moment below 0.02 N·m/kg from 65 %; it crosses zero at 64.8 %)."""
    heel_load_peak_nm: float = 25.0
    """Peak loading-response torque on the heel digit. Assumption: ~0.6 body weight (470 N at 80 kg)
    on the heel tip 6 cm behind the pivot gives 28 N·m; assumed range: ~20 N·m within 30 ms."""
    heel_load_rise_pct: float = 3.0
    """Normative percent gait over which the heel load rises (raised cosine) to its peak: 36 ms at a
    1.2 s stride, so 20 N·m is reached after ~25 ms (assumed range: ~20 N·m within ~30 ms)."""
    heel_load_end_pct: float = 18.0
    """Normative percent gait by which the heel load has faded to zero (assumed range: 15–20 %)."""
    heel_contact_end_pct_stance: float = 55.0
    """Heel rise, in percent of stance: the heel's contact window, in which pushing the heel digit into
    the ground still loads it (literature: heel rise at ~31–34 % gait, Perry & Burnfield)."""
    ground_stiffness_nm_per_deg: float = 3.0
    """K_g: extra digit load per degree the digit is pushed into the ground beyond its nominal angle
    (assumed range: 2–5). Assumption: dominated by the residual limb in the socket and the knee, which yield
    when the digit pushes the shank back (a 5° error changes a toe's load by 15 N·m, a quarter of its
    walking peak); the sole pad and treadmill belt are far stiffer and are neglected."""
    ground_force_max_body_weights: float = 1.2
    """Largest ground force on the foot, in body weights, acting at a digit's tip: caps each digit's
    load at that force × the tip's lever (heel ≈ 56 N·m, each toe half of ≈ 152 N·m at 80 kg). Walking
    and standing. Literature: the vertical ground reaction peaks at ~1.1–1.2 body weights in walking;
    the ground cannot push harder than the body's weight and momentum, however far a digit presses."""
    load_amplitude_cv: float = 0.05
    """Stride-to-stride variation of the ankle moment's amplitude, SD/mean, one draw per stride
    (assumption: within-subject stride-to-stride CV of the peak ankle moment of ~5 %; the normative
    data set's between-subject CV of the peak is 17 %, an upper bound)."""
    load_shape_sd_fraction: float = 0.3
    """Shape variation: per stride the toes' load moves by z·this·SD(φ)·mass, SD(φ) the data set's
    between-subject SD of the moment (normative.ANKLE_MOMENT_SD_NM_PER_KG), z standard normal.
    Assumption: stride-to-stride variation is ~0.3 of the between-subject spread."""
    pose_sd_fraction: float = 0.3
    """Pose variation: per stride the ground's nominal ankle angle moves by z·this·SD(φ)
    (normative.ANKLE_ANGLE_SD_DEG, 2.8–4.4°: ≈ 1° per stride). Assumption as above."""
    first_heel_strike_delay_s: float = 0.3
    """Walking starts in swing; the first heel strike comes this long after `set_condition`
    (assumption: the participant is already walking when the trial starts, in mid-swing)."""

    def __post_init__(self) -> None:
        _check(self)
        _require(self, "body_mass_kg", 30.0 <= self.body_mass_kg <= 200.0, "must be within 30–200 kg")
        _require(self, "stride_time_mean_s", 0.7 <= self.stride_time_mean_s <= 2.5, "must be within 0.7–2.5 s")
        _require(self, "stride_time_cv", self.stride_time_cv <= 0.1, "must be within 0–0.1")
        _require(self, "stride_drift_sd", self.stride_drift_sd <= 0.1, "must be within 0–0.1")
        _require(self, "stride_drift_strides", self.stride_drift_strides >= 1.0, "must be at least 1 stride")
        _require(self, "stance_fraction_min", 0.4 <= self.stance_fraction_min <= self.stance_fraction_mean,
                 "must be within 0.4 and stance_fraction_mean")
        _require(self, "stance_fraction_max", self.stance_fraction_mean <= self.stance_fraction_max <= 0.8,
                 "must be within stance_fraction_mean and 0.8")
        _require(self, "normative_toe_off_pct", 50.0 <= self.normative_toe_off_pct <= 70.0, "must be within 50–70 %")
        _require(self, "heel_load_rise_pct", 0.0 < self.heel_load_rise_pct < self.heel_load_end_pct,
                 "must be positive and below heel_load_end_pct")
        _require(self, "heel_load_end_pct", self.heel_load_end_pct < self.normative_toe_off_pct,
                 "must be below normative_toe_off_pct")
        _require(self, "heel_contact_end_pct_stance", self.heel_contact_end_pct_stance <= 100.0,
                 "must be within 0–100 %")
        _require(self, "ground_force_max_body_weights", 0.5 <= self.ground_force_max_body_weights <= 3.0,
                 "must be within 0.5–3 body weights")


@dataclass(frozen=True)
class PostureSimParams:
    """Ground loads when the participant stands or sits (walking is GaitSimParams)."""

    gravity_m_s2: float = 9.81
    """Standard gravity."""
    standing_weight_share: float = 0.5
    """Share of body weight on the prosthetic foot when standing (assumed range: half; amputees often load
    the prosthetic side a little less)."""
    standing_cop_forward_m: float = 0.04
    """Centre of pressure ahead of the ankle pivot in quiet standing (literature: 4–6 cm, Winter 1995),
    which splits the weight between heel and toes (~13 N·m heel, ~28 N·m toes at 80 kg)."""
    standing_cop_sway_sd_m: float = 0.005
    """SD of the antero-posterior COP sway (literature: RMS ≈ 5 mm in quiet standing, Prieto et al. 1996)."""
    standing_cop_sway_tau_s: float = 1.0
    """Correlation time of the sway, Ornstein–Uhlenbeck (assumption: sway power lies below ~1 Hz)."""
    seated_heel_load_nm: float = 1.0
    """Heel digit load with the foot resting while seated (assumed range: ~2 N·m in total)."""
    seated_toe_load_nm: float = 0.5
    """Load on each toe digit while seated (assumed range: ~2 N·m in total)."""
    seated_ground_stiffness_nm_per_deg: float = 0.3
    """Seated K_g: pushing a digit down only lifts the light shank about the knee (assumption)."""
    seated_load_max_nm: float = 5.0
    """Largest load a digit can get while seated: the weight of shank, socket and prosthesis (~5 kg,
    about half of it at the foot) on a 6–16 cm lever (assumption)."""

    def __post_init__(self) -> None:
        _check(self)
        _require(self, "standing_weight_share", self.standing_weight_share <= 1.0, "must be within 0–1")
        _require(self, "standing_cop_forward_m", self.standing_cop_forward_m <= 0.15, "must be within 0–0.15 m")
        _require(self, "standing_cop_sway_tau_s", self.standing_cop_sway_tau_s > 0, "must be positive")


@dataclass(frozen=True)
class WristSimParams:
    """The wrist exoskeleton joint with the participant's hand in it, and the participant's control."""

    hand_inertia_kg_m2: float = 2.6e-3
    """Hand about the wrist flexion axis (literature: hand ≈ 0.6 % of body mass, 0.48 kg at 80 kg,
    Winter's anthropometric tables; COM ~6.5 cm from the axis, radius of gyration ~4 cm → m(r²+k²))."""
    exo_inertia_kg_m2: float = 7.0e-4
    """Hand base, palm plate and sector pulley (assumption: ~0.15 kg of the paper's 363 g device at ~7 cm)."""
    motor_rotor_inertia_kg_m2: float = 1.05e-6
    """RE-25 rotor (datasheet: ≈ 10.5 g·cm²); reflected through the capstan as ×27²."""
    motor_friction_nm: float = 8.0e-4
    """Coulomb friction at the motor shaft, brushes plus capstan bearings (datasheet: RE-25 no-load
    current ≈ 27 mA × torque constant ≈ 23 mN·m/A ≈ 0.6 mN·m; plus bearings, assumption); ×27 at the
    joint = 0.022 N·m."""
    joint_viscous_nm_s_per_rad: float = 0.005
    """Device viscous damping at the joint (assumption: bearings; the current-controlled motor adds none)."""
    torque_constant_error: float = 0.031
    """Relative error of the wrist motor's torque per commanded N·m (RE-25 torque constant against
    its datasheet value, the amplifier's current gain): the exoskeleton applies (1 + e)·τ_cmd.
    Calibrated on the benchtop static test (Sec. IV-C: 0.0305 N·m RMS); within the ±5–10 % a
    motor's torque constant and a current amplifier's gain differ from their nominal values. Signed:
    a real amplifier can be low (e < 0) as well as high; allowed −0.3…0.3."""
    torque_ripple_fraction: float = 0.02
    """Torque ripple as a fraction of the commanded torque, once per motor revolution (assumption:
    capstan and cable-groove eccentricity; the paper measured 0.0305 N·m RMS static error)."""
    human_stiffness_nm_per_rad: float = 15.0
    """K_h: wrist flexion/extension stiffness with the co-contraction of a precise tracking task
    (assumption within an assumed 10–20 N·m/rad; relaxed wrists are a few N·m/rad). A haptic
    0.5 N·m is felt as 1.9° of deflection."""
    human_damping_nm_s_per_rad: float = 0.3
    """B_h: wrist damping (assumption within an assumed 0.2–0.5 N·m·s/rad); ζ ≈ 0.6 with the inertia."""
    human_torque_max_nm: float = 8.0
    """Largest wrist torque the participant applies (assumption: below the ~10 N·m maximal voluntary
    flexion torque of adult men)."""
    reaction_lag_s: float = 0.010
    """Net lag of the intended wrist angle behind the displayed target (assumed range: 10–20 ms; the low end
    for a trained participant, who anticipates the periodic target, so this is a residual lag and
    far below a visual reaction time). On the walking trajectories (normative ankle / α, α = 0.5)
    this lag alone costs ~1.4° of RMS error: the push-off moves the wrist at ~300 °/s."""
    motor_noise_sd_deg: float = 0.8
    """Stationary SD of the participant's colored motor noise (Ornstein–Uhlenbeck) added to the
    intended angle. Calibrated, not derived: with the default lag, walking trajectories of α = 0.5
    and no haptics the wrist RMS error vs target is ~1.6° (paper: 1.55° after training); noise-free
    and lag-free it is ~0.45° (friction, feed-forward smoothing, encoder). 0 = no motor noise."""
    motor_noise_tau_s: float = 0.3
    """Correlation time of that noise (assumed range: 0.2–0.5 s; slow drifts of a visuomotor tracking loop)."""
    activation_tau_s: float = 0.02
    """Muscle activation time constant that smooths the participant's feed-forward torque
    (literature: 10–40 ms activation dynamics)."""
    internal_model_gain: float = 1.0
    """Fraction of the joint's inertia the participant's feed-forward anticipates (1 = trained: the
    participant has learned the hand + device inertia; 0 = no internal model)."""
    intent_speed_max_deg_s: float = 600.0
    """Fastest intended wrist speed (assumption: ~10 rad/s, fast voluntary wrist movements)."""
    visual_delay_s: float = 0.2
    """Delay from the screen to a visually guided correction (literature: 150–250 ms visuomotor
    delay of manual tracking, e.g. Miall et al. 1993; the middle of that range)."""
    display_frame_rate_hz: float = 60.0
    """The participant display's refresh rate (the GUI redraws at 60 Hz; a 40-inch screen, paper
    Sec. V-B): what is seen is held between frames."""
    visual_feedback_gain_per_s: float = 2.0
    """Rate at which the error seen on the screen (target − wrist, both delayed) is integrated into a
    correction of the aim (assumption: below 1/(2·visual_delay) = 2.5 /s, the stability limit of an
    integrating correction through that delay)."""
    visual_feedback_leak_s: float = 1.0
    """Time constant with which that correction decays (assumption: corrections are not held forever)."""
    ff_initial_skill_fraction: float = 0.6
    """w on day 1 (naive): the fraction of the target the participant anticipates from the displayed
    curve instead of chasing its delayed view (assumption: a naive person already reads the curve
    ahead of the cursor partly). aim = w·target(now − reaction_lag) + (1 − w)·seen target + correction."""
    ff_learning_rate_per_s: float = 1.0 / 300.0
    """Learning rate of that anticipation while walking: dw/dt = rate·(1 − w) (assumption: a tracking
    pattern is learned over 5–10 minutes of practice). Carried from trial to trial within a session
    (one SimBackend = one participant). Only walking trials teach it: tracking while walking is the new
    dual task (paper Sec. V-A: upper-extremity tracking is usually studied seated). 0 = no learning."""
    prior_walking_practice_s: float = 0.0
    """Walking-while-tracking practice before this session (e.g. day 1's 600 s before a day-2
    session): w starts at 1 − (1 − ff_initial_skill_fraction)·exp(−rate·practice). 0 = naive (day 1)."""
    haptic_use_max_fraction: float = 0.5
    """Fraction of the felt haptic torque a fully trained participant counteracts in feed-forward
    (assumption); it grows with w from 0 at ff_initial_skill_fraction: the haptic torque as a learned signal."""
    motor_noise_speed_gain_s_per_deg: float = 0.004
    """Signal-dependent motor noise: the noise innovations scale by 1 + gain·|planned speed| (Harris
    and Wolpert 1998: noise grows with the motor command; assumption: ×2 at 250 °/s)."""

    def __post_init__(self) -> None:
        _check(self, signed=("torque_constant_error",))
        _require(self, "hand_inertia_kg_m2", self.hand_inertia_kg_m2 > 0, "must be positive")
        _require(self, "human_stiffness_nm_per_rad", self.human_stiffness_nm_per_rad > 0, "must be positive")
        _require(self, "reaction_lag_s", self.reaction_lag_s <= 0.5, "must be within 0–0.5 s")
        _require(self, "motor_noise_tau_s", self.motor_noise_tau_s > 0, "must be positive")
        _require(self, "activation_tau_s", self.activation_tau_s > 0, "must be positive")
        _require(self, "internal_model_gain", self.internal_model_gain <= 2.0, "must be within 0–2")
        _require(self, "intent_speed_max_deg_s", self.intent_speed_max_deg_s > 0, "must be positive")
        _require(self, "visual_delay_s", self.visual_delay_s <= 0.5, "must be within 0–0.5 s")
        _require(self, "display_frame_rate_hz", self.display_frame_rate_hz > 0, "must be positive")
        _require(self, "visual_feedback_leak_s", self.visual_feedback_leak_s > 0, "must be positive")
        _require(self, "ff_initial_skill_fraction", self.ff_initial_skill_fraction <= 1.0, "must be within 0–1")
        _require(self, "haptic_use_max_fraction", self.haptic_use_max_fraction <= 1.0, "must be within 0–1")
        _require(self, "torque_ripple_fraction", self.torque_ripple_fraction <= 0.2, "must be within 0–0.2")
        _require(self, "torque_constant_error", -0.3 <= self.torque_constant_error <= 0.3,
                 "must be within −0.3–0.3 (a relative error of the torque constant)")

    def joint_inertia_kg_m2(self, device: DeviceParams) -> float:
        """J = hand + exoskeleton + rotor reflected through the capstan (×ratio²)."""
        return (self.hand_inertia_kg_m2 + self.exo_inertia_kg_m2
                + self.motor_rotor_inertia_kg_m2 * device.capstan_ratio ** 2)


@dataclass(frozen=True)
class SimParams:
    """All parameters of the simulated rig."""

    prosthesis: ProsthesisSimParams = field(default_factory=ProsthesisSimParams)
    gait: GaitSimParams = field(default_factory=GaitSimParams)
    postures: PostureSimParams = field(default_factory=PostureSimParams)
    wrist: WristSimParams = field(default_factory=WristSimParams)
    sensors: SensorSimParams = field(default_factory=SensorSimParams)
