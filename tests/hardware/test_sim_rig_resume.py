"""`--resume` records into the file on the rig the session started on: a session begun on a simulated
rig file with a `sim:` section is refused when resumed on other physics (another rig file, or none),
and resumes on its own rig file (before, it silently simulated another rig into the same file)."""

from __future__ import annotations

from pathlib import Path

import h5py
import yaml

from app.cli import main

ROOT = Path(__file__).resolve().parents[2]
PROTOCOL = ROOT / "protocols" / "benchtop_ankle_torque_accuracy.yaml"


def _rig(path: Path, eta: float) -> str:
    path.write_text(yaml.safe_dump({"rig": path.stem, "backend": "sim", "arming": "none",
                                    "sim": {"sensors": {"strain_gauge_hysteresis_fraction": eta}}}), encoding="utf-8")
    return str(path)


def _aborted_session(tmp_path: Path, rig: str) -> str:
    assert main(["run", str(PROTOCOL), "--rig", rig, "--participant", "B", "--out", str(tmp_path / "s"),
                 "--quiet", "--no-compact"]) == 0
    (path,) = (tmp_path / "s").glob("*.h5")
    with h5py.File(path, "r+") as f:  # as a Ctrl+C leaves it: the trial aborted, the session too
        (name,) = list(f["trials"])
        f["trials"][name].attrs["status"] = "aborted"
        f.attrs["session_status"] = "aborted"
    return str(path)


def test_a_resume_on_other_physics_is_refused_and_on_its_own_rig_it_completes(tmp_path, capsys):
    twin = _rig(tmp_path / "twin.yaml", 0.05)
    other = _rig(tmp_path / "other.yaml", 0.12)
    path = _aborted_session(tmp_path, twin)
    capsys.readouterr()
    for rig_args in (["--rig", other], []):
        assert main(["run", "--resume", path, *rig_args, "--quiet"]) == 2
        err = capsys.readouterr().err
        assert "other physical parameters" in err and twin in err, err
    with h5py.File(path, "r") as f:
        assert len(f["trials"]) == 1  # nothing was recorded by the refused resumes
    assert main(["run", "--resume", path, "--rig", twin, "--quiet"]) == 0
    with h5py.File(path, "r") as f:
        assert f.attrs["session_status"] == "completed"


def test_a_resume_on_another_backend_is_refused(tmp_path, capsys):
    path = _aborted_session(tmp_path, _rig(tmp_path / "twin.yaml", 0.05))
    capsys.readouterr()
    assert main(["run", "--resume", path, "--rig", str(ROOT / "rigs" / "loopback.yaml"), "--quiet"]) == 2
    assert "backend 'sim'" in capsys.readouterr().err
