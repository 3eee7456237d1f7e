"""Build hook: compile the 1 kHz hot path with mypyc (app/compiled.py says which modules and why).

Everything else is in pyproject.toml. The build never fails for want of the compiled modules: with
no C compiler, no mypy, or TELEOP_PURE_PYTHON=1 it installs the pure-Python package and says so.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent


def _compiled_spec():
    spec = importlib.util.spec_from_file_location("_teleop_compiled", ROOT / "app" / "compiled.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _say(msg: str) -> None:
    print(f"teleop build: {msg}", file=sys.stderr)


class OptionalBuildExt(build_ext):
    """Builds the compiled hot path; on any failure removes the manifest, so the sources are used."""

    def run(self) -> None:
        try:
            super().run()
        except Exception as exc:  # noqa: BLE001 - any compiler trouble: fall back to pure Python
            _say(f"compiling the hot path failed ({type(exc).__name__}: {exc}); installing pure Python")
            _compiled_spec().manifest_path(ROOT).unlink(missing_ok=True)


def _extensions() -> list:
    compiled = _compiled_spec()
    compiled.manifest_path(ROOT).unlink(missing_ok=True)
    if os.environ.get(compiled.PURE_ENV, "") not in ("", "0"):
        _say(f"{compiled.PURE_ENV} is set: pure Python, nothing compiled")
        return []
    try:
        from mypyc.build import mypycify
    except ImportError:
        _say("mypyc is not available: pure Python, nothing compiled")
        return []
    sources = [str(compiled.source_path(m, ROOT).relative_to(ROOT)) for m in compiled.COMPILED_MODULES]
    try:
        exts = mypycify(["--ignore-missing-imports", "--follow-imports=silent", *sources], opt_level="3",
                        group_name=compiled.GROUP_NAME)
    except BaseException as exc:  # noqa: BLE001 - mypy reports type errors by SystemExit
        _say(f"mypyc refused the hot path ({type(exc).__name__}: {exc}); pure Python")
        return []
    compiled.write_manifest(ROOT)
    return exts


SHIPPED = ("protocols", "trajectories", "rigs")
"""Folders beside the package that a wheel carries inside it (app/shipped.py finds them either way)."""


class BuildPyWithShipped(build_py):
    """A wheel gets the shipped protocols, trajectories and rig files as `app/_shipped/<name>/`; an
    editable install reads them from the checkout instead."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        for name in SHIPPED:
            target = Path(self.build_lib) / "app" / "_shipped" / name
            shutil.copytree(ROOT / name, target, dirs_exist_ok=True)


setup(ext_modules=_extensions(), cmdclass={"build_ext": OptionalBuildExt, "build_py": BuildPyWithShipped})
