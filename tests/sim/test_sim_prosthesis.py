"""The prosthesis emulator: calibration pose, motor servo limits, cable stretch, ground coupling."""

from __future__ import annotations

import math

import pytest
from sim_testkit import HOLD, command, make

from app.core.kinematics import motor_to_digit_deg
from app.devices.sim.backend import SimBackend
from app.devices.sim.params import cable_compensation_deg_per_nm


def _run(sim: SimBackend, ticks: int, cmd=HOLD) -> None:
    for _ in range(ticks):
        sim.read()
        sim.write(cmd)


def test_at_rest_in_mid_air_digits_sit_at_the_calibration_pose_and_torques_are_near_zero() -> None:
    sim = make("benchtop", seed=4)
    q = sim.params.sensors.digit_encoder_resolution_deg
    torques = []
    for _ in range(1000):
        s = sim.read()
        sim.write(HOLD)
        for i in range(3):
            assert abs(s.digit_angle_deg[i] - sim.calibration_digit_deg[i]) <= 0.5 * q + 1e-9
            assert s.motor_angle_deg[i] == 0.0
        torques.append(s.digit_torque_nm)
    for i in range(3):
        mean = sum(t[i] for t in torques) / len(torques)
        assert abs(mean) < 1.0
        # white noise (0.8 N·m SD) plus a per-seed offset: within 5 SD of the noise and 1 N·m
        assert max(abs(t[i]) for t in torques) < 5.0 * sim.params.sensors.strain_gauge_noise_sd_nm + 1.0
    assert sim.truth.digit_torque_nm == (0.0, 0.0, 0.0)


def test_motor_velocity_limit_holds_on_a_large_step() -> None:
    sim = make("benchtop")
    vmax = sim.device.motor_velocity_max_deg_s
    q = sim.params.sensors.motor_encoder_resolution_deg
    step = command((200.0, -200.0, 100.0))
    prev = sim.read().motor_angle_deg
    fastest = 0.0
    for _ in range(400):
        sim.write(step)
        now = sim.read().motor_angle_deg
        for i in range(3):
            v = abs(now[i] - prev[i]) / sim.device.dt_s
            assert v <= vmax + 2 * q / sim.device.dt_s
            fastest = max(fastest, abs(sim.truth.motor_velocity_deg_s[i]))
        prev = now
    assert fastest == pytest.approx(vmax)  # it did saturate
    # the drums reach their commands, less the drive's static yield under a cable that pulls a digit
    # into its hard stop: by hand, C_s drum degrees per N·m of cable torque (params.py); the dynamic
    # yield has died out (2 s ≫ the drive's 0.1 s integral time)
    _run(sim, 1600, step)
    tr = sim.truth
    c_s = sim.params.prosthesis.drive_static_compliance_deg_per_nm
    for i, cmd in enumerate((200.0, -200.0, 100.0)):
        assert tr.motor_angle_deg[i] == pytest.approx(cmd - c_s * tr.cable_torque_nm[i], abs=0.05)
    assert tr.cable_torque_nm[1] == 0.0 and tr.cable_torque_nm[0] > 100.0  # slack below, pulling above


def test_motor_servo_settles_a_small_step_without_much_overshoot() -> None:
    sim = make("benchtop")
    peak = 0.0
    for _ in range(150):
        sim.write(command((2.0, 2.0, 2.0)))
        peak = max(peak, sim.truth.motor_angle_deg[0])
    assert sim.truth.motor_angle_deg[0] == pytest.approx(2.0, abs=0.01)
    assert 2.0 < peak < 2.0 * 1.10  # ζ = 0.7 overshoots ~5 %


def test_in_mid_air_the_digit_follows_the_drum_through_the_cable_ratio_within_the_play() -> None:
    sim = make("benchtop")
    r = sim.device.drum_per_digit
    _run(sim, 300, command((10.0, 10.0, 10.0)))
    tr = sim.truth
    play = sim.params.prosthesis.bowden_play_deg
    for i in range(3):
        want = sim.calibration_digit_deg[i] + 10.0 / r
        # within the play band (the servo's small overshoot leaves it anywhere in the band)
        assert abs(tr.digit_angle_deg[i] - want) <= 0.5 * play + 1e-9
        assert tr.digit_torque_nm[i] == 0.0


def test_cable_stretch_under_toe_load_matches_the_cable_stiffness() -> None:
    sim = make("walking", seed=2)
    k = sim.params.prosthesis.digit_stiffness_nm_per_deg(sim.device)
    play = sim.params.prosthesis.bowden_play_deg
    pp = sim.params.prosthesis
    mu_beta_max = pp.bowden_capstan_mu_beta + pp.bowden_mu_routing * math.radians(60.0)  # the knee's swing peak
    s_b, tau_b = pp.cable_bedding_stretch_deg, pp.cable_bedding_torque_nm
    q = sim.params.sensors.digit_encoder_resolution_deg
    checked = 0
    for _ in range(4000):
        s = sim.read()
        sim.write(HOLD)
        tr = sim.truth
        tau = tr.digit_torque_nm[1]
        if tau > 40.0:
            checked += 1
            stretch = tr.unstretched_digit_deg[1] - tr.digit_angle_deg[1]
            band = 0.5 * play + mu_beta_max * tau / k
            # linear stretch plus the strands' bedding, s_b·(1 − e^{−τ/τ_b}) (by hand from params.py; the
            # model linearises it about last tick's torque, hence the small slack)
            want = tau / k + s_b * (1.0 - math.exp(-tau / tau_b))
            assert want - band - 0.01 <= stretch <= want + band + 0.01
            # the same from the sensors: digit encoder vs the drum's unstretched angle
            unstretched = motor_to_digit_deg(s.motor_angle_deg[1], sim.calibration_digit_deg[1], 0.0,
                                             sim.device.drum_per_digit)
            measured = unstretched - s.digit_angle_deg[1]
            assert measured == pytest.approx(want, abs=band + q + 0.2)
            assert measured > 2.0  # tens of N·m stretch the cable by degrees
    assert checked > 100


def test_nominal_k_c_is_the_cable_alone_worked_out_by_hand() -> None:
    # by hand: EA = 4e5 N at r_d = 5 cm is k·r_d² = 1000 N·m/rad = 17.453 N·m per digit degree; one N·m
    # stretches the cable by 1/17.453° of digit, r_d/r_pm = 2 drum degrees per digit degree:
    # 2/17.453 = 0.11459 drum °/N·m. (Only the cable: the k_c the walking protocols use is identified
    # on the benchtop, tests/benchtop/test_kc_identification.py.)
    sim = SimBackend()
    assert sim.nominal_k_c_deg_per_nm == pytest.approx(0.11459, abs=1e-5)
    assert cable_compensation_deg_per_nm(sim.params.prosthesis, sim.device) == pytest.approx(0.11459, abs=1e-5)
    # a toe's 70 N·m maximum stretches the cable by 70/17.453 = 4.01° of digit angle (3–5° assumed)
    assert 70.0 / sim.params.prosthesis.digit_stiffness_nm_per_deg(sim.device) == pytest.approx(4.0107, abs=1e-3)


def test_pushing_the_toes_into_the_ground_raises_their_load_by_the_series_stiffness() -> None:
    sim = make("standing", seed=5, params=_no_sway())
    _run(sim, 500)
    before = sim.truth.digit_torque_nm
    d_digit = 2.0
    r = sim.device.drum_per_digit
    _run(sim, 500, command((0.0, r * d_digit, r * d_digit)))
    after = sim.truth.digit_torque_nm
    k = sim.params.prosthesis.digit_stiffness_nm_per_deg(sim.device)
    kg = sim.params.gait.ground_stiffness_nm_per_deg
    series = k * kg / (k + kg)
    # standing loads the toes above the tension that takes up the play: only the conduit's friction band
    # (capstan law) can delay the drive point, by at most its full width 2·μβ·τ/k
    pp = sim.params.prosthesis
    for i in (1, 2):
        assert before[i] > pp.bowden_play_taut_nm
        band = 2.0 * pp.bowden_capstan_mu_beta * after[i] / k
        assert series * (d_digit - band) - 0.1 <= after[i] - before[i] <= series * d_digit + 0.1
    assert after[0] == pytest.approx(before[0], abs=0.5)


def test_torque_control_converges_to_the_commanded_digit_torque() -> None:
    """Eq. 4 (θ̇_pm = k_p·τ_error) has a well-defined equilibrium: the digit moves until the ground
    gives the commanded torque."""
    sim = make("standing", seed=6, params=_no_sway())
    k_p = 25.0
    dt = sim.device.dt_s
    desired = (25.0, 30.0, 8.0)
    drum = [0.0, 0.0, 0.0]
    got, measured = [], []
    for k in range(3000):
        s = sim.read()
        for i in range(3):
            drum[i] += dt * k_p * (desired[i] - s.digit_torque_nm[i])
        sim.write(command((drum[0], drum[1], drum[2])))
        if k >= 2000:
            got.append(sim.truth.digit_torque_nm)
            measured.append(s.digit_torque_nm)
    sp = sim.params.sensors
    worst = sp.strain_gauge_gain_error_max + sp.strain_gauge_hysteresis_fraction
    for i in range(3):
        mean = sum(g[i] for g in measured) / len(measured)
        assert mean == pytest.approx(desired[i], abs=0.6)  # the loop closes on what the gauge reads
        true = sum(g[i] for g in got) / len(got)  # the truth is off by the gauge's error only
        assert abs(true - desired[i]) <= worst * desired[i] + 1.0


def test_digit_angle_stays_within_its_hard_stops() -> None:
    sim = make("benchtop")
    _run(sim, 500, command((1000.0, -1000.0, 1000.0)))
    tr = sim.truth
    assert tr.digit_angle_deg[0] == sim.device.digit_angle_max_deg
    assert tr.digit_angle_deg[1] == sim.device.digit_angle_min_deg
    assert all(sim.device.digit_angle_min_deg <= a <= sim.device.digit_angle_max_deg for a in tr.digit_angle_deg)


def test_a_nan_motor_command_holds_the_last_valid_setpoint() -> None:
    sim = make("benchtop")
    _run(sim, 200, command((5.0, 5.0, 5.0)))
    _run(sim, 200, command((math.nan, math.inf, 5.0)))
    assert sim.truth.motor_angle_deg == pytest.approx((5.0, 5.0, 5.0), abs=1e-3)
    assert all(math.isfinite(a) for a in sim.read().digit_angle_deg)


def _no_sway():
    from dataclasses import replace

    from app.devices.sim.params import PostureSimParams, SimParams
    return SimParams(postures=replace(PostureSimParams(), standing_cop_sway_sd_m=0.0))


def test_bowden_friction_is_a_hysteresis_band_of_the_play_width() -> None:
    def ramp(sim: SimBackend, start: float, end: float, ticks: int = 1000) -> None:
        for k in range(ticks + 200):
            x = start + (end - start) * min(k / ticks, 1.0)
            sim.write(command((x, x, x)))

    sim_up = make("benchtop")
    ramp(sim_up, 0.0, 10.0)  # reach 10° of drum from below
    sim_down = make("benchtop")
    ramp(sim_down, 0.0, 20.0)
    ramp(sim_down, 20.0, 10.0)  # and from above
    gap = sim_down.truth.digit_angle_deg[1] - sim_up.truth.digit_angle_deg[1]
    assert sim_down.truth.motor_angle_deg[1] == pytest.approx(sim_up.truth.motor_angle_deg[1], abs=1e-3)
    assert gap == pytest.approx(sim_up.params.prosthesis.bowden_play_deg, abs=0.02)


def test_servo_discretization_matches_the_continuous_step_response() -> None:
    from app.devices.sim.prosthesis import servo_zoh

    f_hz, zeta, dt = 30.0, 0.7, 0.001
    f11, f12, f21, f22, g1, g2 = servo_zoh(f_hz, zeta, dt)
    w = 2 * math.pi * f_hz
    wd = w * math.sqrt(1 - zeta * zeta)
    th, om = 0.0, 0.0
    for n in range(1, 60):
        th, om = f11 * th + f12 * om + g1, f21 * th + f22 * om + g2
        t = n * dt
        exact = 1 - math.exp(-zeta * w * t) * (math.cos(wd * t) + zeta / math.sqrt(1 - zeta * zeta) * math.sin(wd * t))
        assert th == pytest.approx(exact, abs=1e-9)


def test_cable_tension_takes_up_the_play_leaving_the_conduit_friction() -> None:
    """In the rigid frame (benchtop torque test) a loaded cable is seated: reaching the same drum angle
    from below and from above leaves a torque gap of the friction band 2·μβ·τ/k only, not of the
    slack cable's play (params.py, bowden_play_taut_nm), which the mid-air test above still sees."""
    from app.core import benchtop as bt

    def settle(path: list[float]) -> float:
        sim = SimBackend(seed=3)
        sim.open()
        sim.set_condition("benchtop", bt.ANKLE_TORQUE_RESPONSE)
        for a, b in zip(path[:-1], path[1:], strict=True):
            for k in range(1000):
                x = a + (b - a) * (k + 1) / 1000
                sim.write(command((x, x, x)))
        _run(sim, 200, command((path[-1],) * 3))
        return sim.truth.digit_torque_nm[1]

    low, high = settle([0.0, 2.6]), settle([0.0, 3.1, 2.6])  # drum degrees; ~14 N·m in the frame
    pp = SimBackend().params.prosthesis
    sim = SimBackend()
    k = pp.digit_stiffness_nm_per_deg(sim.device)
    kg = sim.benchtop_params.frame_stiffness_nm_per_deg(sim.device)
    series = k * kg / (k + kg)
    assert min(low, high) > 2.0 * pp.bowden_play_taut_nm  # seated cable
    gap = high - low
    assert 0.0 < gap <= series * 2.0 * pp.bowden_capstan_mu_beta * high / k + 1e-6
    assert gap < 0.5 * series * pp.bowden_play_deg  # the slack play alone would leave twice this and more
