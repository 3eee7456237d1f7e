"""The controller core stays a plain, deterministic library: it imports nothing from the rest of `app`,
no clock, thread, file, numpy, HDF5 or Qt module (its time comes in with each sample), and no module of
it grows past 400 lines."""

from __future__ import annotations

import ast
from pathlib import Path

CORE = Path(__file__).resolve().parents[2] / "app" / "core"
FORBIDDEN = {"numpy", "scipy", "time", "threading", "multiprocessing", "asyncio", "os", "sys", "io", "pathlib",
             "shutil", "tempfile", "socket", "select", "signal", "subprocess", "mmap", "pickle", "json", "csv",
             "yaml", "h5py", "logging", "PySide6", "PyQt5", "PyQt6", "pyqtgraph", "matplotlib"}


def _imports(path: Path) -> list[str]:
    names: list[str] = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.append(node.module)
    return names


def test_core_imports_only_itself_and_plain_standard_modules():
    sources = sorted(CORE.rglob("*.py"))
    assert len(sources) > 10
    for path in sources:
        for name in _imports(path):
            top = name.split(".")[0]
            assert top not in FORBIDDEN, f"{path.relative_to(CORE)} imports {name}"
            if top == "app":
                assert name == "app.core" or name.startswith("app.core."), f"{path.relative_to(CORE)} imports {name}"


def test_no_core_module_over_400_lines():
    for path in CORE.rglob("*.py"):
        assert len(path.read_text().splitlines()) <= 400, path
