"""Every `teleop` command turns bad paths and bad files into exit 2 with one line (issue 12, item 9)."""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from app.cli import main

REPO = Path(__file__).resolve().parents[1]
DEMO = str(REPO / "protocols" / "demo.yaml")


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str]:
    rc = main(list(argv))
    err = capsys.readouterr().err
    assert "Traceback" not in err, err
    return rc, err


@contextlib.contextmanager
def _read_only_dir(tmp_path: Path) -> Iterator[Path]:
    """A folder nobody may write to: chmod as a normal user; as root (chmod does not stop root) a
    read-only tmpfs mount, always unmounted; skipped when neither works."""
    ro = tmp_path / "ro"
    ro.mkdir()
    if os.geteuid() != 0:
        ro.chmod(0o555)
        try:
            yield ro
        finally:
            ro.chmod(0o755)
        return
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(ro)], capture_output=True)
    if done.returncode != 0:
        pytest.skip(f"running as root and cannot mount a read-only tmpfs ({done.stderr.decode().strip()})")
    try:
        yield ro
    finally:
        subprocess.run(["umount", str(ro)], check=False)


@pytest.mark.parametrize("command", ["run", "gui", "demo"])
def test_out_is_an_existing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str) -> None:
    target = tmp_path / "afile"
    target.write_text("x")
    argv = {"run": ["run", DEMO, "--quiet"], "gui": ["gui", "--protocol", DEMO], "demo": ["demo", "--headless"]}
    rc, err = _run(capsys, *argv[command], "--out", str(target))
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "--out" in err, err


def test_out_under_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "afile").write_text("x")
    rc, err = _run(capsys, "run", DEMO, "--quiet", "--out", str(tmp_path / "afile" / "sub"))
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "afile" in err, err


def test_out_on_a_read_only_mount(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with _read_only_dir(tmp_path) as ro:
        for out in (ro, ro / "new"):
            rc, err = _run(capsys, "run", DEMO, "--quiet", "--out", str(out))
            assert rc == 2 and len(err.strip().splitlines()) == 1 and "--out" in err, err


def test_analyze_out_is_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from tests.analysis.fixtures import paper_like_session, write_session

    session = tmp_path / "s.h5"
    write_session(str(session), paper_like_session())
    (tmp_path / "afile").write_text("x")
    rc, err = _run(capsys, "analyze", str(session), "--out", str(tmp_path / "afile"))
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "--out" in err, err


@pytest.mark.parametrize("argv", [["validate", "{fifo}"], ["rig", "check", "{fifo}"], ["analyze", "{fifo}"],
                                  ["run", "{fifo}", "--quiet"], ["run", DEMO, "--rig", "{fifo}", "--quiet"],
                                  ["run", "--resume", "{fifo}", "--quiet"], ["analyze", "/dev/zero"],
                                  ["run", "--resume", "{dir}", "--quiet"], ["validate", "/dev/zero"]])
def test_bad_files_are_one_line_and_exit_2(tmp_path: Path, argv: list[str]) -> None:
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    args = [a.format(fifo=fifo, dir=tmp_path) for a in argv]
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    try:
        out = ["--out", str(tmp_path / "out")] if args[0] == "run" else []
        done = subprocess.run([sys.executable, "-m", "app", *args, *out],
                              capture_output=True, text=True, timeout=60, cwd=tmp_path, env=env)
    except subprocess.TimeoutExpired:
        pytest.fail(f"teleop {' '.join(args)} hangs")
    assert "Traceback" not in done.stderr, done.stderr
    assert done.returncode == 2, (done.returncode, done.stderr)
    lines = [ln for ln in done.stderr.splitlines() if ln.strip() and "protocol(s) invalid" not in ln
             and "rig file(s) invalid" not in ln]
    assert len(lines) == 1, done.stderr


def test_run_without_participant_is_refused_with_what_to_pass(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc, err = _run(capsys, "run", DEMO, "--quiet", "--out", str(tmp_path / "out"))
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert "--participant ID missing" in err and "--participant dry-run" in err
    assert not list((tmp_path / "out").glob("*.h5"))  # nothing recorded


def test_every_command_line_argument_has_help_text() -> None:
    import argparse

    from app.cli import build_parser

    missing = []

    def walk(parser: argparse.ArgumentParser, path: str) -> None:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, f"{path} {name}")
            elif not isinstance(action, argparse._HelpAction) and not action.help:
                missing.append(f"{path} {'/'.join(action.option_strings) or action.dest}")

    walk(build_parser(), "teleop")
    assert not missing, missing


def test_run_writes_a_session_log_beside_the_session_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    protocol = tmp_path / "short.yaml"
    protocol.write_text("name: short\ndescription: one short trial\nblocks:\n  - name: walk\n    kind: testing\n"
                        "    posture: walking\n    mode: position\n    haptics: true\n    ilc: {last_s: 1}\n"
                        "    trials:\n      - {name: passive, trajectory: passive_walking.csv, x_axis: gait, duration_s: 3}\n")
    assert main(["run", str(protocol), "--participant", "P09", "--out", str(tmp_path / "out"), "--quiet"]) == 0
    session = Path(capsys.readouterr().out.strip().splitlines()[-1])
    lines = session.with_suffix(".log").read_text(encoding="utf-8").splitlines()
    text = [ln.split("  ", 1)[1] for ln in lines]
    assert text[0] == f"session file {session.name}"
    assert text[1].startswith("session start: participant P09, protocol short")
    assert text[2] == "trial 1 start: walk/passive (position, walking, haptics on, 3 s)"
    assert text[3] == "trial 1 at 2.000 s: iterative learning on"
    assert text[4].startswith("trial 1 end: walk/passive completed after 3.000 s")
    assert text[5] == "session end: completed, 1 trial(s) run" and text[-1] == "teleop run ended: file closed"
