"""The compiled hot path (app/compiled.py): it is what runs after `pip install -e .`, it gives exactly
the runs the Python sources give, and a stale build never shadows an edited source."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest

import app.compiled as compiled

ROOT = Path(__file__).resolve().parents[1]

# A closed loop whose every row is printed as float64 bytes in hex: position walking with haptics
# and learning, then torque walking, each 4 simulated seconds (heel strikes, ramp in, ILC switch on).
_RUN = """
import sys, numpy as np
import app.compiled as c
c.use_fresh_build()  # what every entry point does first
from app.runtime.dryrun import simulate, walking_spec
out = []
for mode in ("position", "torque"):
    sink, res, _ = simulate(walking_spec(mode=mode, duration_s=4.0, ilc_last_s=2.0), seed=5)
    out.append(np.asarray(sink.trials[0], dtype=np.float64))
print(c.in_use())
print(np.concatenate(out).tobytes().hex())
"""


def _run(pure: bool) -> tuple[bool, np.ndarray]:
    env = dict(os.environ)
    env.pop(compiled.PURE_ENV, None)
    if pure:
        env[compiled.PURE_ENV] = "1"
    proc = subprocess.run([sys.executable, "-c", _RUN], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    flag, data = proc.stdout.split()
    return flag == "True", np.frombuffer(bytes.fromhex(data), dtype=np.float64)


def _have_compiler() -> bool:
    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    return shutil.which(cc) is not None


@pytest.mark.skipif(not _have_compiler() or os.environ.get(compiled.PURE_ENV, "") not in ("", "0"),
                    reason="no C compiler here (or pure Python asked for): the build installs pure Python")
def test_the_installed_package_runs_the_compiled_hot_path():
    ok, why = compiled.check_build()
    assert ok, f"{why} — the 100x-real-time budget needs it (run `python3 -m pip install -e .`)"
    import app.core.controller  # noqa: F401 - imported to see which file Python took

    assert compiled.in_use()


def test_compiled_and_pure_python_give_bit_identical_runs():
    compiled_flag, fast = _run(pure=False)
    pure_flag, slow = _run(pure=True)
    assert not pure_flag
    if not compiled_flag:
        pytest.skip("no compiled build installed: nothing to compare the sources with")
    assert fast.size == slow.size > 8000 * 30
    same = (fast == slow) | (np.isnan(fast) & np.isnan(slow))
    assert same.all(), f"first difference at flat index {int(np.argmin(same))}"


def _fake_build(root: Path) -> None:
    """Sources, extension files and manifest laid out as a build leaves them (the files are empty)."""
    suffix = compiled.importlib.machinery.EXTENSION_SUFFIXES[0]
    for m in compiled.COMPILED_MODULES:
        src = compiled.source_path(m, root)
        src.parent.mkdir(parents=True, exist_ok=True)
        src.write_text(f"# {m}\n")
        src.with_name(src.stem + suffix).write_bytes(b"")
    compiled.write_manifest(root)


def test_an_edited_source_makes_the_build_stale_and_says_how_to_rebuild(tmp_path, monkeypatch):
    monkeypatch.delenv(compiled.PURE_ENV, raising=False)
    monkeypatch.setattr(compiled.importlib.util, "find_spec", lambda name: object())  # the shared library
    _fake_build(tmp_path)
    assert compiled.check_build(tmp_path)[0]

    compiled.source_path("app.core.safety", tmp_path).write_text("# edited\n")
    ok, why = compiled.check_build(tmp_path)
    assert not ok
    assert "older than app/core/safety.py" in why and "pip install -e ." in why

    compiled.source_path("app.core.safety", tmp_path).write_text("# app.core.safety\n")  # edit undone
    assert compiled.check_build(tmp_path)[0]


def test_no_manifest_an_incomplete_build_or_the_switch_mean_pure_python(tmp_path, monkeypatch):
    monkeypatch.delenv(compiled.PURE_ENV, raising=False)
    monkeypatch.setattr(compiled.importlib.util, "find_spec", lambda name: object())
    _fake_build(tmp_path)
    monkeypatch.setenv(compiled.PURE_ENV, "1")
    assert compiled.check_build(tmp_path) == (False, f"pure Python ({compiled.PURE_ENV} is set)")
    monkeypatch.delenv(compiled.PURE_ENV)

    manifest = compiled.manifest_path(tmp_path)
    digests = json.loads(manifest.read_text())
    manifest.unlink()
    assert "no readable" in compiled.check_build(tmp_path)[1]
    manifest.write_text(json.dumps(digests))

    ext = next(compiled.source_path("app.runtime.trial", tmp_path).parent.glob("trial.*"))
    ext.unlink()
    assert "incomplete: no extension for app.runtime.trial" in compiled.check_build(tmp_path)[1]


def test_pure_python_is_imported_from_the_sources():
    env = dict(os.environ, **{compiled.PURE_ENV: "1"})
    code = ("import app.compiled as k; k.use_fresh_build(); import app.core.controller as c; "
            "print(c.__file__); print(k.STATUS[1])")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    path, why = proc.stdout.splitlines()
    assert path.endswith(os.path.join("app", "core", "controller.py"))
    assert compiled.PURE_ENV in why
