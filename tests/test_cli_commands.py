"""The `teleop` commands as a user types them, their exit codes and outputs: `validate` (0, or 2 with
`FILE:LINE: field: what`), `run` (0; 2 on a bad protocol or `--only`, with nothing written; 3 when a
trial fails; `--only` runs just that block or trial), `demo --headless` (the whole demo, headless)."""

from __future__ import annotations

from pathlib import Path

import h5py
import pytest

import app.devices.factory
from app.cli import main
from app.devices.backend import Backend
from app.devices.errors import LinkLost
from app.recording.reader import read_session
from tests.recorded_limits import check_session_file

REPO = Path(__file__).resolve().parents[1]
PROTOCOLS = sorted((REPO / "protocols").glob("*.yaml"))
SHORT = REPO / "tests" / "ui" / "short.yaml"
"""seated/sine 3 s, walking/passive 8 s, torque/more_pf 3 s."""


def _teleop(capsys, *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err, cap.err
    return rc, cap.out, cap.err


def _groups(path) -> list[tuple[str, str, int]]:
    with h5py.File(path, "r") as f:
        return [(f"{f['trials'][k].attrs['block']}/{f['trials'][k].attrs['trial']}", str(f["trials"][k].attrs["status"]),
                 int(f["trials"][k].attrs["n_rows"])) for k in sorted(f["trials"])]


def test_validate_accepts_every_shipped_protocol(capsys):
    rc, out, err = _teleop(capsys, "validate", *map(str, PROTOCOLS))
    assert rc == 0, err
    for p in PROTOCOLS:
        assert str(p) in out or p.name in out, out


def test_validate_names_the_file_the_line_and_the_field_and_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    lines = SHORT.read_text().splitlines()
    at = next(i for i, ln in enumerate(lines) if "duration_s: 8" in ln)
    lines[at] = lines[at].replace("duration_s: 8", "duration_s: -8")
    bad.write_text("\n".join(lines) + "\n")
    rc, _, err = _teleop(capsys, "validate", str(SHORT), str(bad))
    assert rc == 2
    problems = [ln for ln in err.splitlines() if ln.startswith(str(bad))]
    assert len(problems) == 1, err
    assert problems[0].startswith(f"{bad}:{at + 1}:") and "duration_s" in problems[0], problems[0]
    assert str(SHORT) not in err.replace(str(bad), "")  # the good file is not blamed


def test_run_refuses_a_bad_protocol_with_exit_2_and_writes_nothing(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(SHORT.read_text().replace("mode: torque", "mode: impedance"))
    out = tmp_path / "out"
    rc, stdout, err = _teleop(capsys, "run", str(bad), "--participant", "dry-run", "--out", str(out), "--quiet")
    assert rc == 2 and stdout == ""
    assert len(err.strip().splitlines()) >= 1 and f"{bad}:" in err and "mode" in err, err
    assert not out.exists() or not any(out.iterdir()), "nothing starts on an invalid protocol"


@pytest.mark.parametrize("only, want", [("walking/passive", [("walking/passive", 8000)]),
                                        ("torque", [("torque/more_pf", 3000)])])
def test_run_only_runs_that_trial_or_block(tmp_path, capsys, only, want):
    rc, stdout, err = _teleop(capsys, "run", str(SHORT), "--participant", "dry-run", "--out", str(tmp_path), "--only", only, "--quiet")
    assert rc == 0, err
    path = Path(stdout.strip().splitlines()[-1])
    assert [(k, n) for k, _, n in _groups(path)] == want
    assert {s for _, s, _ in _groups(path)} == {"completed"}


@pytest.mark.parametrize("only, allowed", [("walking/nope", "its trials are: walking/passive"),
                                           ("nope", "blocks are: seated, torque, walking")])
def test_run_only_with_an_unknown_name_exits_2_naming_what_exists(tmp_path, capsys, only, allowed):
    """Before, an unknown trial of a known block listed the blocks, not the block's trials."""
    rc, stdout, err = _teleop(capsys, "run", str(SHORT), "--participant", "dry-run", "--out", str(tmp_path), "--only", only, "--quiet")
    assert rc == 2 and stdout == "" and len(err.strip().splitlines()) == 1, err
    assert allowed in err, err
    assert not list(tmp_path.glob("*.h5"))


class _LinkDropsAt(Backend):
    """The simulated rig, whose link is lost at read `at` of the session (a failed trial)."""

    def __init__(self, inner: Backend, at: int) -> None:
        self.inner, self.at, self.reads = inner, at, 0

    def open(self) -> None:
        self.inner.open()

    def close(self) -> None:
        self.inner.close()

    def set_condition(self, posture: str, mode: str) -> None:
        self.inner.set_condition(posture, mode)

    def show_target(self, x: float) -> None:
        self.inner.show_target(x)

    def set_benchtop_reference(self, value: float) -> None:
        self.inner.set_benchtop_reference(value)

    def benchtop_measured(self) -> float:
        return self.inner.benchtop_measured()

    def write(self, command) -> None:
        self.inner.write(command)

    def read(self):
        s = self.inner.read()
        self.reads += 1
        if self.reads == self.at:
            raise LinkLost("link lost (test)", s)
        return s


def test_run_exits_3_when_a_trial_fails_and_the_file_says_why(tmp_path, capsys, monkeypatch):
    real = app.devices.factory.make_backend
    monkeypatch.setattr(app.devices.factory, "make_backend", lambda *a, **kw: _LinkDropsAt(real(*a, **kw), 3000 + 2500))
    rc, stdout, err = _teleop(capsys, "run", str(SHORT), "--participant", "dry-run", "--out", str(tmp_path), "--quiet")
    assert rc == 3, err
    path = Path(stdout.strip().splitlines()[-1])
    info = read_session(path)
    walk = next(t for t in info.trials if t.key == "walking/passive")
    assert walk.status == "interrupted" and "link lost (test)" in walk.reason
    assert walk.n_rows == 2500  # the tick of the fault is its last row (safe state in that tick)
    check_session_file(path)


def test_demo_headless_runs_the_whole_demo_into_one_file(tmp_path, capsys):
    """The demo without a screen: the run, then its analysis (report and figures beside the file)."""
    rc, stdout, err = _teleop(capsys, "demo", "--headless", "--out", str(tmp_path))
    assert rc == 0, err
    assert "running the demo headless" in err
    (path,) = tmp_path.glob("*.h5")
    assert str(path) in stdout
    report = next(tmp_path.glob("*_analysis")) / "report.html"
    assert report.exists() and "<img" in report.read_text() and str(report) in stdout
    assert _groups(path) == [("seated_sine/sine", "completed", 30_000),
                             ("position_walking/passive_walking", "completed", 60_000),
                             ("torque_walking/more_plantarflexion", "completed", 30_000)]
    assert read_session(path).session_status == "completed"
    check_session_file(path)
