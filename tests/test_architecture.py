"""The layers and their one-way arrows (docs/architecture.md), checked on the source with `ast`.

- app/core imports nothing of the project outside itself, and no clock, file, thread, numpy or GUI;
- only app/ui and app/cli.py import app.ui; only app/ui imports Qt; app/ui imports no app.devices;
- app/analysis imports neither app.runtime nor app.ui (nor app.devices), and reads session files
  through app.recording.reader only (no h5py of its own);
- app/cohort imports only itself, app.runtime, app.recording, app.analysis, app.protocol, app.core and
  the package root (never app.ui or app.devices); only app/cli.py imports app/cohort; only app/cohort
  imports dask;
- no import circle between app modules (lazy imports inside functions count too);
- outside app/devices (and the tests) no module constructs a backend class: they ask
  `app.devices.factory.make_backend` for one;
- no module in app/ is over 400 lines.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _runtime_nodes(tree: ast.AST):
    """Every node but those under `if TYPE_CHECKING:` (imports for type hints only never run)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and getattr(child.test, "id", getattr(child.test, "attr", "")) == "TYPE_CHECKING":
                stack.extend(child.orelse)
                continue
            stack.append(child)


def _imports() -> dict[str, set[str]]:
    """Module → the app modules it imports (`from a.b import c` counts a.b, and a.b.c if c is a module)."""
    modules = {_module_name(p): p for p in (ROOT / "app").rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        found: set[str] = set()
        for node in _runtime_nodes(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                found.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module)
                found.update(f"{node.module}.{a.name}" for a in node.names)
        graph[name] = {m for m in found if m in modules and m != name}
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_analysis_imports_neither_the_runtime_nor_the_gui() -> None:
    graph = _imports()
    bad = sorted((m, d) for m, deps in graph.items() if m.startswith("app.analysis")
                 for d in deps if d.startswith(("app.runtime", "app.ui", "app.devices")))
    assert bad == []


COHORT_MAY_IMPORT = ("app.cohort", "app.runtime", "app.recording", "app.analysis", "app.protocol", "app.core")
COHORT_ROOT_MODULES = {"app", "app.compiled", "app.cli_paths"}


def test_the_cohort_uses_the_runtime_recording_and_analysis_and_nothing_above() -> None:
    graph = _imports()
    bad = sorted((m, d) for m, deps in graph.items() if m.startswith("app.cohort")
                 for d in deps if not (d.startswith(COHORT_MAY_IMPORT) or d in COHORT_ROOT_MODULES))
    assert bad == []
    users = sorted(m for m, deps in graph.items() if not m.startswith("app.cohort")
                   for d in deps if d.startswith("app.cohort") and m != "app.cli")
    assert users == []
    dask_users = sorted(_rel(p) for p in _sources() if not _rel(p).startswith("app/cohort/")
                        and any(n.split(".")[0] in ("dask", "distributed") for n in _all_imports(p)))
    assert dask_users == []


def test_the_analysis_reads_session_files_through_the_reader_only() -> None:
    """No module of app/analysis imports h5py: the file layout is known in app/recording/reader.py."""
    users = []
    for path in (ROOT / "app" / "analysis").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module] if isinstance(node, ast.ImportFrom) and node.module else [])
            if any(n.split(".")[0] == "h5py" for n in names):
                users.append(path.name)
    assert users == []


def test_no_import_circle_among_app_modules() -> None:
    assert _cycles(_imports()) == []


CORE_FORBIDDEN = {"numpy", "time", "threading", "os", "h5py", "PySide6", "pyqtgraph", "io", "pathlib",
                  "shutil", "socket", "select", "subprocess", "multiprocessing", "signal", "asyncio",
                  "datetime", "logging", "sys", "tempfile", "random", "queue", "concurrent"}
"""A clock, a file, a thread, a process, a console, numpy or the GUI: none belong in the core."""
QT = ("PySide6", "pyqtgraph", "shiboken6")


def _all_imports(path: Path) -> set[str]:
    """Every module name `path` imports, project or not, at any depth of the file."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names)
    return found


def _sources(under: str = "app") -> list[Path]:
    return sorted((ROOT / under).rglob("*.py"))


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def test_the_core_imports_nothing_but_itself_and_pure_standard_modules() -> None:
    bad = []
    for path in _sources("app/core"):
        for name in sorted(_all_imports(path)):
            top = name.split(".")[0]
            if (top == "app" and not (name.startswith("app.core.") or name == "app.core")) or top in CORE_FORBIDDEN:
                bad.append((_rel(path), name))
    assert bad == []


def test_only_the_gui_and_the_command_line_import_the_gui_and_only_the_gui_imports_qt() -> None:
    bad = []
    for path in _sources():
        rel = _rel(path)
        in_ui = rel.startswith("app/ui/")
        for name in _all_imports(path):
            if name.startswith("app.ui") and not (in_ui or rel == "app/cli.py"):
                bad.append((rel, name))
            if name.split(".")[0] in QT and not in_ui:
                bad.append((rel, name))
            if in_ui and name.startswith("app.devices"):
                bad.append((rel, name))
    assert bad == []


def _backend_classes() -> set[str]:
    """Names of the classes in app/devices that are backends (subclass `Backend`, or are named so)."""
    names = set()
    for path in _sources("app/devices"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef):
                bases = {b.id if isinstance(b, ast.Name) else getattr(b, "attr", "") for b in node.bases}
                if "Backend" in bases or (node.name.endswith("Backend") and node.name != "Backend"):
                    names.add(node.name)
    return names


def test_only_the_devices_package_constructs_a_backend() -> None:
    backends = _backend_classes()
    assert "SimBackend" in backends  # the check sees the classes it guards
    bad = []
    for path in _sources():
        if _rel(path).startswith("app/devices/"):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call):
                f = node.func
                called = f.id if isinstance(f, ast.Name) else (f.attr if isinstance(f, ast.Attribute) else "")
                if called in backends:
                    bad.append((_rel(path), node.lineno, called))
    assert bad == []


def test_no_module_is_over_400_lines() -> None:
    long = [(_rel(p), n) for p in _sources() if (n := len(p.read_text(encoding="utf-8").splitlines())) > 400]
    assert long == []


def test_nothing_points_outside_the_repository() -> None:
    """Docstrings, comments and docs cite the repository's own docs, not design notes or development
    issues a user of this repository does not have."""
    # spelled in pieces so that this file, which must name them, does not itself match
    pattern = ("DESIGN" + ".md", "br" + "ief", ".." + "/shared")
    bad = []
    for path in [*_sources(), *_sources("tests"), *_sources("bench"), *_sources("tools"),
                 *sorted((ROOT / "docs").rglob("*.md")), ROOT / "README.md"]:
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if any(p in line for p in pattern):
                bad.append(f"{_rel(path)}:{i}: {line.strip()[:80]}")
    assert bad == []
