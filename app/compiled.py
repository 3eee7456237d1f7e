"""The 1 kHz hot path's compiled build: which modules, whether they are in use, and why not.

The controller core, the simulated rig and the trial loop are plain, type-annotated Python. To reach
the ≥ 100× real time on one core, `pip install -e .` also compiles exactly these modules
with mypyc (setup.py) into C extensions that sit beside their sources; the sources stay the truth
and the two give bit-identical runs (tests/test_compiled_build.py). Python imports an extension
before a source of the same name, so a compiled module would shadow later edits of its source; to
rule that out the build writes a manifest of the sources' SHA-256, and `use_fresh_build()` (run when
`app` is imported) falls back to the sources, all of them, when any compiled module's source no
longer matches (with a warning that says how to rebuild), when there is no build, or when the
environment sets `TELEOP_PURE_PYTHON=1` (to step through the core in a debugger, or to compare).

This module imports nothing from `app` (setup.py loads it on its own).
"""

from __future__ import annotations

import hashlib
import importlib.abc
import importlib.machinery
import importlib.util
import json
import os
import sys
from pathlib import Path

COMPILED_MODULES: tuple[str, ...] = (
    "app.core.samples",
    "app.core.benchtop",
    "app.core.kinematics",
    "app.core.position_control",
    "app.core.torque_control",
    "app.core.laws.base",
    "app.core.laws.position",
    "app.core.laws.torque",
    "app.core.laws.benchtop",
    "app.core.gait",
    "app.core.ilc",
    "app.core.safety",
    "app.core.controller",
    "app.devices.sim.gait",
    "app.devices.sim.loads",
    "app.devices.sim.participant",
    "app.devices.sim.prosthesis",
    "app.devices.sim.sensors",
    "app.devices.sim.wrist",
    "app.devices.sim.backend",
    "app.protocol.interp",
    "app.runtime.row",
    "app.runtime.trial",
)
"""Compiled together (one shared library: they call each other as C functions)."""

GROUP_NAME = "teleop_hot_path"
"""mypyc's shared library is the top-level module `teleop_hot_path__mypyc`."""
MANIFEST_NAME = "_compiled_manifest.json"
PURE_ENV = "TELEOP_PURE_PYTHON"
_ROOT = Path(__file__).resolve().parent.parent  # the directory that holds the `app` package


def source_path(module: str, root: Path = _ROOT) -> Path:
    return root.joinpath(*module.split(".")).with_suffix(".py")


def source_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def manifest_path(root: Path = _ROOT) -> Path:
    return root / "app" / MANIFEST_NAME


def write_manifest(root: Path) -> Path:
    """Record the SHA-256 of each compiled module's source (setup.py, before compiling)."""
    digests = {m: source_digest(source_path(m, root)) for m in COMPILED_MODULES}
    path = manifest_path(root)
    path.write_text(json.dumps({"modules": digests}, indent=1, sort_keys=True) + "\n")
    return path


def _extension_path(module: str, root: Path) -> Path | None:
    base = source_path(module, root).with_suffix("")
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        candidate = base.with_name(base.name + suffix)
        if candidate.exists():
            return candidate
    return None


def check_build(root: Path = _ROOT) -> tuple[bool, str]:
    """(the compiled build can be used, why or why not)."""
    if os.environ.get(PURE_ENV, "") not in ("", "0"):
        return False, f"pure Python ({PURE_ENV} is set)"
    missing = [m for m in COMPILED_MODULES if _extension_path(m, root) is None]
    if len(missing) == len(COMPILED_MODULES):
        return False, "pure Python (no compiled build; `python3 -m pip install -e .` makes one with mypyc)"
    if missing:
        return False, f"pure Python (the compiled build is incomplete: no extension for {missing[0]})"
    if importlib.util.find_spec(f"{GROUP_NAME}__mypyc") is None:
        return False, f"pure Python (the compiled build's shared library {GROUP_NAME}__mypyc is missing)"
    try:
        recorded = json.loads(manifest_path(root).read_text())["modules"]
    except (OSError, ValueError, KeyError):
        return False, f"pure Python (the compiled build has no readable {MANIFEST_NAME})"
    stale = [m for m in COMPILED_MODULES if recorded.get(m) != source_digest(source_path(m, root))]
    if stale:
        return False, (f"pure Python: the compiled build is older than {source_path(stale[0], root).relative_to(root)}"
                       f"{f' and {len(stale) - 1} more' if len(stale) > 1 else ''}; rebuild with "
                       f"`python3 -m pip install -e .` to run compiled again")
    return True, f"compiled ({len(COMPILED_MODULES)} hot-path modules built by mypyc)"


class _SourceFirst(importlib.abc.MetaPathFinder):
    """Imports the compiled modules from their `.py` sources, never from the extensions beside them."""

    def __init__(self, root: Path) -> None:
        self.root = root

    def find_spec(self, fullname, path=None, target=None):  # noqa: ANN001 - importlib's signature
        if fullname not in COMPILED_MODULES:
            return None
        src = source_path(fullname, self.root)
        return importlib.util.spec_from_file_location(fullname, src,
                                                      loader=importlib.machinery.SourceFileLoader(fullname, str(src)))


STATUS: tuple[bool, str] = (False, "not checked yet")
"""What `use_fresh_build` decided for this process: (compiled in use, explanation)."""


def use_fresh_build(root: Path = _ROOT, warn: bool = True) -> tuple[bool, str]:
    """Decide, once per process and before any hot-path module is imported, compiled or sources."""
    global STATUS
    if any(isinstance(f, _SourceFirst) for f in sys.meta_path):
        return STATUS
    ok, why = check_build(root)
    if not ok:
        sys.meta_path.insert(0, _SourceFirst(root))
        if warn and "older than" in why:
            print(f"teleop: warning: {why}", file=sys.stderr)
    STATUS = (ok, why)
    return STATUS


def in_use() -> bool:
    """True when the imported controller really is the compiled one."""
    mod = sys.modules.get("app.core.controller")
    return mod is not None and not str(getattr(mod, "__file__", "")).endswith(".py")
