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

import pytest

import app.compiled as compiled
from app.core.params import Gains

ROOT = Path(__file__).resolve().parents[1]

# Every path of the hot path, each run digested row by row (sha256 of the float64 bytes, so a
# difference names its case): each control mode and posture the shipped protocols use (their first
# 3 s), walking with haptics and learning switching on, the safe paths (E-STOP, abort's ramp out, a
# NaN sensor and a stale stream tripping the watchdog) and the recorder (every dataset and event of the
# file a RecorderSink writes).
_RUN = r"""
import dataclasses, hashlib, sys, tempfile
from pathlib import Path
import numpy as np
import app.compiled as c
c.use_fresh_build()  # what every entry point does first
import h5py
from app.core.samples import SensorSample
from app.devices.backend import Backend
from app.devices.factory import make_backend
from app.protocol.loader import load_plan
from app.recording.recorder import SessionRecorder
from app.recording.records import SessionMeta
from app.recording.sink import RecorderSink
from app.runtime.clock import VirtualClock
from app.runtime.dryrun import walking_spec
from app.runtime.memory import MemorySink
from app.runtime.trial import StopRequest, run_trial

class Faulty(Backend):
    # the simulated rig, with one hostile sensor stream injected from tick `at`
    def __init__(self, inner, at, kind):
        self.inner, self.at, self.kind, self.k, self.last = inner, at, kind, 0, None
    def open(self): self.inner.open()
    def close(self): self.inner.close()
    def set_condition(self, posture, mode): self.inner.set_condition(posture, mode)
    def show_target(self, x): self.inner.show_target(x)
    def set_benchtop_reference(self, v): self.inner.set_benchtop_reference(v)
    def benchtop_measured(self): return self.inner.benchtop_measured()
    def write(self, cmd): self.inner.write(cmd)
    def read(self):
        s = self.inner.read()
        self.k += 1
        if self.kind == "nan" and self.k == self.at:
            return dataclasses.replace(s, wrist_angle_deg=float("nan"))
        if self.kind == "stale" and self.k >= self.at and self.last is not None:
            return self.last
        self.last = s
        return s

class StopAt:
    # the virtual clock, with a stop request (abort / E-STOP) arriving at tick `at`
    def __init__(self, stop, at, how):
        self.c, self.stop, self.at, self.how, self.k = VirtualClock(), stop, at, how, 0
        self.name = self.c.name
    def start(self): self.c.start()
    def wait_until(self, t):
        self.k += 1
        if self.k == self.at:
            getattr(self.stop, self.how)("bit-identity test")
        return self.c.wait_until(t)

def run(spec, seed=5, fault=None, stop_how=None, sink=None):
    backend = make_backend("sim", seed=seed, device=spec.device)
    if fault:
        backend = Faulty(backend, 1200, fault)
    stop = StopRequest()
    clock = StopAt(stop, 1500, stop_how) if stop_how else VirtualClock()
    sink = sink or MemorySink()
    backend.open()
    try:
        run_trial(0, spec, backend, __import__("app.core.params", fromlist=["Fit"]).Fit(), sink, clock, stop)
    finally:
        backend.close()
    return sink

cases = {}
seen = set()
for p in sorted(Path("protocols").glob("*.yaml")):
    for spec in load_plan(p).trials:
        key = (spec.mode, spec.posture, spec.haptics, spec.x_axis)
        if key not in seen:
            seen.add(key)
            cases["/".join(map(str, key))] = run(dataclasses.replace(spec, duration_s=3.0, ilc_last_s=None))
for mode in ("position", "torque"):
    cases[f"walk {mode} ILC"] = run(walking_spec(mode=mode, duration_s=4.0, ilc_last_s=2.0))
walk = walking_spec(mode="position", duration_s=3.0, ilc_last_s=None)
cases["estop"] = run(walk, stop_how="emergency_stop")
cases["abort"] = run(walk, stop_how="abort")
cases["nan sensor"] = run(walk, fault="nan")
cases["stale sensor"] = run(walk, fault="stale")
from app.recording.schema import COLUMN_OFFSETS
SAFE = COLUMN_OFFSETS["safe"]  # by name: since the row grew target_tick and target_time_s, -4 is not it
out = ["COMPILED" if c.in_use() else "PURE"]
for name, sink in cases.items():
    rows = np.asarray(sink.trials[0], dtype=np.float64)
    out.append(f"{name}\t{len(rows)}\t{int(rows[:, SAFE].sum()) if rows.size else 0}\t"
               f"{hashlib.sha256(rows.tobytes()).hexdigest()}")
with tempfile.TemporaryDirectory() as d:
    now = [0.0]
    rec = SessionRecorder.create(d, SessionMeta(participant="B", protocol_name="bits", seed=5), clock=lambda: now[0])
    run(walking_spec(mode="torque", duration_s=3.0), sink=RecorderSink(rec))
    rec.close()
    h = hashlib.sha256()
    with h5py.File(rec.path, "r") as f:
        g = f["trials"][sorted(f["trials"])[0]]
        for name in sorted(g):
            data = g[name][()]
            h.update(name.encode() + (data.tobytes() if data.dtype.kind != "V" else repr(data.tolist()).encode()))
        n_rows = int(g.attrs["n_rows"])
    out.append(f"recorder file\t{n_rows}\t0\t{h.hexdigest()}")
print("\n".join(out))
"""


def _run(pure: bool) -> tuple[bool, dict[str, tuple[int, int, str]]]:
    env = dict(os.environ)
    env.pop(compiled.PURE_ENV, None)
    if pure:
        env[compiled.PURE_ENV] = "1"
    proc = subprocess.run([sys.executable, "-c", _RUN], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    flag, *lines = proc.stdout.strip().splitlines()
    cases = {}
    for line in lines:
        name, n, n_safe, digest = line.split("\t")
        cases[name] = (int(n), int(n_safe), digest)
    return flag == "COMPILED", cases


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
    """Every mode, the safe paths and the recorder. In CI (CI=true) a missing build fails: the check
    would otherwise pass by comparing nothing."""
    compiled_flag, fast = _run(pure=False)
    pure_flag, slow = _run(pure=True)
    assert not pure_flag
    modes = {name.split("/")[0] for name in slow if "/" in name}
    assert {"position", "torque"} <= modes and len(modes) >= 5, modes  # the benchtop tests too
    # the safe paths really ran: E-STOP and a NaN end the trial in their tick, the abort after its
    # 0.5-s ramp, a stale stream once it has been stale for `stale_ticks`
    assert (slow["estop"][0], slow["nan sensor"][0], slow["abort"][0]) == (1500, 1200, 1500 + 500)
    assert 1200 < slow["stale sensor"][0] <= 1200 + Gains().stale_ticks
    assert all(n_safe >= 1 for name, (_, n_safe, _) in slow.items() if name != "recorder file")
    assert slow["recorder file"][0] == 3000
    if not compiled_flag:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(f"no compiled build installed in CI: {compiled.check_build()[1]}")
        pytest.skip("no compiled build installed: nothing to compare the sources with")
    differ = [name for name in slow if fast.get(name) != slow[name]]
    assert not differ, f"compiled and pure Python differ in: {differ}"
    assert fast.keys() == slow.keys()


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
