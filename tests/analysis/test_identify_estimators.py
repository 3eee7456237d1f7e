"""The identification's estimators on synthetic steps whose parameters are known by construction (the
model's equations written out here, step by step), and `teleop identify`'s bad-input errors."""

from __future__ import annotations

import numpy as np
import pytest

from app.analysis.identify.cable import band_at_steps, fit_cable
from app.analysis.identify.gauges import fit_gauges, play_sequence
from app.analysis.identify.servo import servo_response
from app.analysis.identify.steps import StepMeans
from app.cli import main

LOADS = np.array([0, 10, 20, 30, 40, 50, 60, 50, 40, 30, 20, 10] * 2 + [0], dtype=float)


def test_the_play_operator_reads_low_loading_and_high_unloading():
    p = play_sequence(np.array([0.0, 10.0, 20.0, 10.0, 0.0]), 0.2)
    # 10 and 20 on the way up: 8 and 16; down to 10: 16 is within 10 ± 2? no, clamped to 12; at 0: 0
    assert p == pytest.approx([0.0, 8.0, 16.0, 12.0, 0.0])


def test_the_band_follows_the_pay_out_until_it_meets_the_edge():
    u = [0.0, 1.0, 0.9, -0.1]  # pay-out steps of +1, −0.1, −1
    d = band_at_steps(u, [0.0, 10.0, 10.0, 10.0], [0, 1, 2, 3], c=0.05, mu_beta=0.2, half_play=0.2, taut_nm=5.0)
    w = 0.2 * 0.05 * 10.0  # 0.1: at 10 N·m the play is taken up, the capstan band is μβ·c·τ
    assert d == pytest.approx([0.0, w, w - 0.1, -w])


def _steps(values: np.ndarray, means: dict) -> StepMeans:
    return StepMeans("synthetic/steps", values, tuple("loading" for _ in values), means,
                     {k: np.full_like(v, 0.4) for k, v in means.items()})


def test_the_gauge_fit_recovers_hysteresis_and_gains_known_by_construction():
    eta, gains, offsets = 0.12, np.array([0.95, 1.03, 1.1]), np.array([0.3, -0.2, 0.1])
    rng = np.random.default_rng(3)
    p = play_sequence(LOADS, eta)
    reading = gains * p[:, None] + offsets + rng.normal(0.0, 0.02, (len(LOADS), 3))
    fit = fit_gauges([_steps(LOADS, {"benchtop_measured": LOADS, "digit_torque_nm": reading})])
    assert fit.hysteresis_fraction == pytest.approx(eta, abs=3 * fit.hysteresis_se + 1e-4)
    assert fit.hysteresis_se < 0.002
    assert fit.gains == pytest.approx(tuple(gains), abs=0.005)
    assert fit.noise_sd_nm == pytest.approx(0.4)


def test_the_gauge_fit_says_what_is_missing():
    with pytest.raises(ValueError, match="no known-torque"):
        fit_gauges([])
    flat = np.zeros(5)
    with pytest.raises(ValueError, match="loads that differ"):
        fit_gauges([_steps(flat, {"benchtop_measured": flat, "digit_torque_nm": np.zeros((5, 3))})])


def test_the_cable_fit_recovers_a_cable_written_out_step_by_step():
    c, sb, tb, mb, hp, taut, cs = 0.08, 0.4, 10.0, 0.15, 0.25, 5.0, 0.006
    drum_per_digit = 2.0
    psi0 = np.array([26.5, 13.2, 13.3])
    # the drum's pay-out follows the load (a controller compensating k_c·τ); the digit: ψ = u − D − c·τ − s(τ)
    theta = np.outer(LOADS, [0.15, 0.16, 0.14]) + 53.0
    cmd = theta + cs * LOADS[:, None]
    u = theta / drum_per_digit
    psi = np.empty_like(u)
    for i in range(3):
        d = band_at_steps(u[:, i].tolist(), LOADS.tolist(), list(range(len(LOADS))), c, mb, hp, taut)
        psi[:, i] = u[:, i] - d - c * LOADS - sb * (1 - np.exp(-LOADS / tb)) + psi0[i] - u[0, i]
    steps = _steps(LOADS, {"benchtop_measured": LOADS, "motor_angle_cmd_deg": cmd, "motor_angle_deg": theta,
                           "digit_angle_deg": psi, "digit_torque_nm": np.outer(LOADS, [1, 1, 1])})
    fit = fit_cable([steps], drum_per_digit, tb, taut)
    assert fit.drive_compliance_deg_per_nm == pytest.approx(cs, abs=1e-9)
    assert fit.cable_compliance_deg_per_nm == pytest.approx(c, rel=1e-4)
    assert fit.bedding_stretch_deg == pytest.approx(sb, abs=1e-3)
    assert fit.capstan_mu_beta == pytest.approx(mb, abs=1e-3)
    assert fit.play_half_width_deg == pytest.approx(hp, abs=1e-3)
    assert fit.residual_rms_deg < 1e-4


def test_the_servo_model_is_the_textbook_second_order_at_low_frequency():
    # a 2nd-order servo lags by atan(2ζr/(1 − r²)), r = f/f_n; the zero-order hold adds half a tick
    f = np.array([1.0, 5.0, 10.0])
    h = servo_response(f, 40.0, 0.7)
    r = f / 40.0
    lag = np.degrees(np.arctan2(2 * 0.7 * r, 1 - r * r)) + 360.0 * f * 0.0005
    assert -np.degrees(np.angle(h)) == pytest.approx(lag, abs=0.02)
    assert np.abs(h) == pytest.approx(1.0 / np.sqrt((1 - r * r) ** 2 + (2 * 0.7 * r) ** 2), abs=1e-3)


def test_teleop_identify_refuses_files_without_a_benchtop_trial(tmp_path, capsys):
    assert main(["identify", str(tmp_path / "missing.h5")]) == 2
    assert "missing.h5" in capsys.readouterr().err


def test_teleop_identify_does_not_overwrite_an_existing_rig_file(tmp_path, capsys):
    out = tmp_path / "twin.yaml"
    out.write_text("rig: mine\n", encoding="utf-8")
    assert main(["identify", str(tmp_path / "x.h5"), "--out", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert out.read_text(encoding="utf-8") == "rig: mine\n"


def test_teleop_identify_names_the_tests_to_record_when_a_file_has_none_it_uses(tmp_path, capsys):
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    assert main(["run", str(root / "protocols" / "benchtop_wrist_static.yaml"), "--backend", "sim",
                 "--participant", "B", "--out", str(tmp_path), "--quiet"]) == 0
    capsys.readouterr()
    (session,) = tmp_path.glob("*.h5")
    assert main(["identify", str(session)]) == 2
    err = capsys.readouterr().err
    assert "no usable benchtop trial" in err and "benchtop_cable_loading" in err


def test_the_band_runs_along_the_path_so_a_drive_that_overshoots_ends_inside_it():
    """The drum moved 0.3° and back to 0.25° on the way to a step: along the path the band's state ends
    at w − 0.05 = 0.05; the step ends alone (0 → 0.25) would put it on the edge, 0.1."""


    tau = [10.0, 10.0, 10.0]
    along = band_at_steps([0.0, 0.3, 0.25], tau, [0, 2], c=0.05, mu_beta=0.2, half_play=0.0, taut_nm=5.0)
    ends = band_at_steps([0.0, 0.25], [10.0, 10.0], [0, 1], c=0.05, mu_beta=0.2, half_play=0.0, taut_nm=5.0)
    assert along == pytest.approx([0.0, 0.05])
    assert ends == pytest.approx([0.0, 0.1])


def test_a_sweep_aborted_early_leaves_the_servo_unidentified_and_the_gauges_identified(tmp_path, capsys):
    """A sweep stopped after two of its 3 s segments (its committed rows cut, as an abort leaves them):
    the servo is not identified and says why; the known-torque trial is identified all the same."""
    from pathlib import Path

    import h5py

    root = Path(__file__).resolve().parents[2]
    for name in ("benchtop_ankle_position", "benchtop_ankle_torque_accuracy"):
        assert main(["run", str(root / "protocols" / f"{name}.yaml"), "--backend", "sim", "--participant", "B",
                     "--out", str(tmp_path), "--quiet"]) == 0
    (sweep,) = tmp_path.glob("*ankle_position*.h5")
    with h5py.File(sweep, "r+") as f:
        (g,) = f["trials"].values()
        g.attrs["n_rows"] = 7000  # 1 s lead-in + two 3 s segments
        g.attrs["status"] = "aborted"
    capsys.readouterr()
    assert main(["identify", *map(str, sorted(tmp_path.glob("*.h5")))]) == 0
    out = capsys.readouterr()
    assert "strain_gauge_hysteresis_fraction" in out.out
    assert "servo_natural_frequency_hz" not in out.out
    assert "not identified: drum servo" in out.out and "drum servo not identified" in out.err
    assert "whole sweep segments" in out.err


def test_without_a_load_cell_the_protocols_step_values_are_the_known_torques(tmp_path, capsys):
    """A rig that records no known torque (benchtop_measured NaN: masses hung by hand, no load cell on
    aux) is identified from the protocol's step values, and says so; on the simulated rig, whose loads
    settle on the step values, the estimates agree with the load cell's within a thousandth."""
    import shutil
    from pathlib import Path

    import h5py

    root = Path(__file__).resolve().parents[2]
    assert main(["run", str(root / "protocols" / "benchtop_cable_loading.yaml"), "--backend", "sim",
                 "--participant", "B", "--out", str(tmp_path), "--quiet", "--seed", "2"]) == 0
    (cell,) = tmp_path.glob("*.h5")
    by_hand = tmp_path / "by_hand.h5"
    shutil.copy(cell, by_hand)
    with h5py.File(by_hand, "r+") as f:
        (g,) = f["trials"].values()
        g["benchtop_measured"][...] = np.nan

    def eta(path: Path) -> tuple[float, str]:
        capsys.readouterr()
        assert main(["identify", str(path)]) == 0
        out = capsys.readouterr()
        line = next(x for x in out.out.splitlines() if x.startswith("sensors.strain_gauge_hysteresis_fraction"))
        return float(line.split()[1]), out.err

    with_cell, err_cell = eta(cell)
    without, err = eta(by_hand)
    assert "benchtop_reference" in err and "benchtop_reference" not in err_cell
    assert without == pytest.approx(with_cell, abs=1e-3)


def test_the_gauges_play_runs_along_a_load_that_overshoots():
    """A load that overshoots to 12 N·m on its way to 10: along the path the play keeps 12·(1 − η) = 9.6
    (inside 10 ± 2); from the step values alone it would read 10·(1 − η) = 8."""
    from app.analysis.identify.gauges import play_at_steps

    values = np.array([0.0, 10.0])
    steps = StepMeans("synthetic/overshoot", values, ("loading", "loading"),
                      {"benchtop_measured": values}, {},
                      path={"benchtop_measured": np.array([0.0, 12.0, 10.0]), "step_index": np.array([0, 2])})
    assert play_at_steps(steps, 0.2) == pytest.approx([0.0, 9.6])
    assert play_sequence(values, 0.2) == pytest.approx([0.0, 8.0])


def test_the_twins_name_is_a_valid_rig_name_whatever_the_file_is_called(tmp_path, capsys):
    """A rig's name is 1–32 ASCII characters (the handshake's identity): a long or non-ASCII file name
    still gives a twin that `teleop rig check` accepts (before, the stem was written as it was)."""
    from pathlib import Path

    import yaml

    root = Path(__file__).resolve().parents[2]
    assert main(["run", str(root / "protocols" / "benchtop_cable_loading.yaml"), "--backend", "sim",
                 "--participant", "B", "--out", str(tmp_path), "--quiet"]) == 0
    (session,) = tmp_path.glob("*.h5")
    out = tmp_path / "Prüfstand Zwilling des Labors, Dezember 2026.yaml"
    assert main(["identify", str(session), "--out", str(out)]) == 0
    name = yaml.safe_load(out.read_text(encoding="utf-8"))["rig"]
    assert name.isascii() and 1 <= len(name) <= 32
    capsys.readouterr()
    assert main(["rig", "check", str(out)]) == 0
