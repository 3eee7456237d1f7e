"""A rig file's `sim:` section (app/devices/rig_sim.py): what it may hold, every refusal as
`FILE:LINE: sim.group.field: what; allowed`, how it lands on `Rig`, on the simulated rig's parameters
and in `teleop rig check`."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest

from app.cli import main
from app.devices.factory import make_backend
from app.devices.rig_file import RigError, load_rig
from app.devices.rig_sim import SIM_RIG_FIELDS, apply_sim_overrides, sim_overrides_dict
from app.devices.sim.params import SimParams
from app.devices.sim.population import draw_participant
from app.runtime.control.api import ControlConfig
from app.runtime.control.rig_link import build_backend

IDENTIFIED = """rig: bench-7
backend: sim
sim:
  prosthesis: {cable_stiffness_n_per_m: 2.5e5, digit_dynamics: false, digit_substeps: 3}
  sensors:
    strain_gauge_hysteresis_fraction: 0.0
    strain_gauge_gain_heel: 1.04
    strain_gauge_gain_lateral: null
  wrist: {torque_constant_error: -0.05, motor_friction_nm: 9.0e-4}
"""


def _rig(tmp_path: Path, text: str, name: str = "r.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def _messages(tmp_path: Path, text: str) -> list[str]:
    with pytest.raises(RigError) as exc:
        load_rig(_rig(tmp_path, text))
    return exc.value.messages


def test_the_section_lands_on_the_rig_as_frozen_hashable_overrides(tmp_path):
    rig = load_rig(_rig(tmp_path, IDENTIFIED))
    assert rig.sim_overrides == (
        ("prosthesis", (("cable_stiffness_n_per_m", 2.5e5), ("digit_dynamics", False), ("digit_substeps", 3))),
        ("sensors", (("strain_gauge_hysteresis_fraction", 0.0), ("strain_gauge_gain_heel", 1.04),
                     ("strain_gauge_gain_lateral", None))),
        ("wrist", (("torque_constant_error", -0.05), ("motor_friction_nm", 9.0e-4))))
    assert isinstance(rig.sim_overrides[0][1][2][1], int) and hash(rig) == hash(load_rig(tmp_path / "r.yaml"))
    assert sim_overrides_dict(rig.sim_overrides)["wrist"] == {"torque_constant_error": -0.05, "motor_friction_nm": 9.0e-4}
    assert load_rig(Path(__file__).resolve().parents[2] / "rigs" / "sim.yaml").sim_overrides == ()


def test_the_overrides_go_on_top_of_the_drawn_participant_and_leave_the_rest(tmp_path):
    rig = load_rig(_rig(tmp_path, IDENTIFIED))
    drawn = draw_participant(5)[0]
    p = apply_sim_overrides(drawn, rig)
    assert p.prosthesis.cable_stiffness_n_per_m == 2.5e5 and p.prosthesis.digit_dynamics is False
    assert p.prosthesis.digit_substeps == 3 and p.prosthesis.servo_natural_frequency_hz == 60.0
    assert p.sensors.fixed_gauge_gains() == (1.04, None, None)
    assert p.wrist.torque_constant_error == -0.05 and p.wrist.motor_friction_nm == 9.0e-4
    # the participant's own values are the seed's, untouched
    assert p.wrist.visual_delay_s == drawn.wrist.visual_delay_s != SimParams().wrist.visual_delay_s
    assert p.gait == drawn.gait and p.postures == drawn.postures
    assert apply_sim_overrides(drawn, None) is drawn


def test_every_path_that_builds_a_simulated_rig_from_the_file_gets_its_values(tmp_path):
    path = _rig(tmp_path, IDENTIFIED)
    rig = load_rig(path)
    headless = make_backend("sim", seed=5, rig=rig, draw_participant=True)  # teleop run --rig
    process, name, arming, link = build_backend(ControlConfig(rig=str(path), seed=5), None)  # the control process
    try:
        for backend in (headless, process):
            assert backend.params == apply_sim_overrides(draw_participant(5)[0], rig)
        assert (name, arming, link) == ("bench-7", "none", False)
    finally:
        process.close()


@pytest.mark.parametrize("text, expected", [
    (IDENTIFIED.replace("  wrist: {torque", "  gait: {body_mass_kg: 70}\n  wrist: {torque"),
     r"r\.yaml:9: sim\.gait: is the participant's .* comes from --seed .*; allowed: prosthesis, sensors, wrist$"),
    (IDENTIFIED.replace("  sensors:", "  sensorz:"),
     r"r\.yaml:5: sim\.sensorz: unknown group 'sensorz' \(did you mean 'sensors'\?\); allowed: prosthesis, sensors, wrist$"),
    (IDENTIFIED.replace("motor_friction_nm: 9.0e-4", "human_stiffness_nm_per_rad: 20"),
     r"r\.yaml:9: sim\.wrist\.human_stiffness_nm_per_rad: 'human_stiffness_nm_per_rad' is the participant's .*"
     r"comes from --seed .*; allowed in sim\.wrist: exo_inertia_kg_m2, motor_rotor_inertia_kg_m2, "
     r"motor_friction_nm, joint_viscous_nm_s_per_rad, torque_constant_error, torque_ripple_fraction$"),
    (IDENTIFIED.replace("cable_stiffness_n_per_m:", "cable_stifness_n_per_m:"),
     r"r\.yaml:4: sim\.prosthesis\.cable_stifness_n_per_m: unknown field 'cable_stifness_n_per_m' \(did you mean "
     r"'cable_stiffness_n_per_m'\?\); allowed in sim\.prosthesis: servo_natural_frequency_hz, .*drive_integral_s$"),
    (IDENTIFIED.replace("torque_constant_error: -0.05", "torque_constant_error: -0.31"),
     r"r\.yaml:9: sim\.wrist\.torque_constant_error: must be within −0\.3–0\.3 .*, got -0\.31$"),
    (IDENTIFIED.replace("strain_gauge_gain_heel: 1.04", "strain_gauge_gain_heel: 0.2"),
     r"r\.yaml:7: sim\.sensors\.strain_gauge_gain_heel: must be a gain factor within 0\.5–1\.5 .*, got 0\.2$"),
    (IDENTIFIED.replace("strain_gauge_hysteresis_fraction: 0.0", "strain_gauge_hysteresis_fraction: 0.6"),
     r"r\.yaml:6: sim\.sensors\.strain_gauge_hysteresis_fraction: must be within 0–0\.5, got 0\.6$"),
    (IDENTIFIED.replace("cable_stiffness_n_per_m: 2.5e5", "cable_stiffness_n_per_m: -2"),
     r"r\.yaml:4: sim\.prosthesis\.cable_stiffness_n_per_m: must not be negative, got -2\.0$"),
    (IDENTIFIED.replace("digit_dynamics: false", "digit_dynamics: 1"),
     r"r\.yaml:4: sim\.prosthesis\.digit_dynamics: must be true or false, got the number 1$"),
    (IDENTIFIED.replace("digit_substeps: 3", "digit_substeps: 2.5"),
     r"r\.yaml:4: sim\.prosthesis\.digit_substeps: must be a whole number, got the number 2\.5$"),
    (IDENTIFIED.replace("motor_friction_nm: 9.0e-4", "motor_friction_nm: null"),
     r"r\.yaml:9: sim\.wrist\.motor_friction_nm: must be a number, got nothing \(null\)$"),
    (IDENTIFIED.replace("  wrist: {torque_constant_error: -0.05, motor_friction_nm: 9.0e-4}", "  wrist: 3"),
     r"r\.yaml:9: sim\.wrist: must be a mapping of WristSimParams fields, got the number 3$"),
])
def test_each_problem_is_one_located_message_that_says_what_is_allowed(tmp_path, text, expected):
    messages = _messages(tmp_path, text)
    assert len(messages) == 1, messages
    assert re.search(expected, messages[0]), messages[0]
    assert messages[0].startswith(str(tmp_path / "r.yaml") + ":")


def test_a_hardware_rig_file_may_not_have_one(tmp_path):
    loopback = (Path(__file__).resolve().parents[2] / "rigs" / "loopback.yaml").read_text()
    line = loopback.count("\n") + 1
    (message,) = _messages(tmp_path, loopback + "sim:\n  sensors: {strain_gauge_noise_sd_nm: 0.3}\n")
    assert re.search(rf"r\.yaml:{line}: sim: allowed only with backend: sim \(this rig's backend is udp\); .*remove "
                     r"the section or set backend: sim$", message), message


def test_every_problem_of_a_file_is_reported_at_once(tmp_path):
    text = IDENTIFIED.replace("2.5e5", "5").replace("-0.05", "0.5").replace("  sensors:", "  postures:")
    lines = [m.split(": ", 2)[0].rsplit(":", 1)[1] + " " + m.split(": ", 2)[1] for m in _messages(tmp_path, text)]
    assert lines == ["4 sim.prosthesis.cable_stiffness_n_per_m", "5 sim.postures", "9 sim.wrist.torque_constant_error"]


def test_the_allowed_wrist_fields_are_the_exoskeletons_own():
    # the wrist's benchtop rigs (no hand in the exoskeleton) use exactly these fields of WristSimParams
    src = (Path(__file__).resolve().parents[2] / "app" / "devices" / "sim" / "benchtop.py").read_text()
    used = set(re.findall(r"\bwrist\.([a-z]+_\w+)", src))
    assert used == set(SIM_RIG_FIELDS["wrist"])


def test_rig_check_shows_the_overrides(tmp_path):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["rig", "check", str(_rig(tmp_path, IDENTIFIED))]) == 0
    text = out.getvalue()
    assert "  sim (on top of the participant's parameters):" in text
    assert "    prosthesis: cable_stiffness_n_per_m=250000, digit_dynamics=false, digit_substeps=3" in text
    assert ("    sensors: strain_gauge_hysteresis_fraction=0, strain_gauge_gain_heel=1.04, "
            "strain_gauge_gain_lateral=null (drawn per seed)") in text
    assert "    wrist: torque_constant_error=-0.05, motor_friction_nm=0.0009" in text
