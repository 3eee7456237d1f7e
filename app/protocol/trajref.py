"""A protocol's `trajectory:` field -> `SineTrajectory` or a loaded trajectory table.

Forms (docs/protocols.md):
- inline `sine: {amplitude_deg, frequency_hz, window_s?, offset_deg?}` (against time);
- a CSV path: relative to the protocol file, or a bare file name, looked up next to the protocol
  first and then in the repository's `trajectories/` directory;
- benchtop tests (paper Sec. IV; read by `benchref.py`): `sweep: {frequencies_hz, amplitude,
  seconds_each?, offset?}` and `steps: {values, seconds_each, repeats?, directions?, average_last_s?}`.
Each CSV is read once per protocol, however many trials use it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from app.protocol.benchref import BENCHTOP_FORMS, read_steps, read_sweep
from app.protocol.csvtable import LoadedTable, read_table
from app.protocol.errors import Report, did_you_mean
from app.protocol.schema import INVALID, check_keys, describe_type, join, read_number, read_positive
from app.protocol.spec import SineTrajectory
from app.protocol.yamltree import YMap, YNode, YScalar
from app.shipped import shipped_dir

TRAJECTORIES_DIR = shipped_dir("trajectories")
SINE_KEYS = ("amplitude_deg", "frequency_hz", "window_s", "offset_deg")
SINE_MAX_FREQUENCY_HZ = 20.0
"""Above the 6 Hz walking content and the devices' bandwidth (paper Sec. IV); a typo guard."""
SINE_MAX_WINDOW_S = 600.0
"""The longest fade-in window of an inline sine."""


class TrajectoryReader:
    """Reads trajectory fields for one protocol file, caching each CSV by resolved path."""

    def __init__(self, protocol_dir: Path, report: Report) -> None:
        self.protocol_dir = protocol_dir
        self.report = report
        self._cache: dict[Path, tuple[LoadedTable | None, list[str]]] = {}

    def read(self, node: YNode, line: int, path: str) -> Any:
        if isinstance(node, YMap):
            return self._read_inline(node, path)
        if isinstance(node, YScalar) and isinstance(node.value, str) and node.value.strip():
            return self._read_file(node.value.strip(), line, path)
        self.report.add(line, path, "must be a CSV file name (e.g. passive_walking.csv) or an inline "
                                    f"{{sine: {{amplitude_deg: ..., frequency_hz: ...}}}} (benchtop tests: "
                                    f"{{sweep: {{...}}}} or {{steps: {{...}}}}); got {describe_type(node)}")
        return INVALID

    def _read_inline(self, node: YMap, path: str) -> Any:
        check_keys(node, ("sine", *BENCHTOP_FORMS), path, self.report)
        forms = [k for k in ("sine", *BENCHTOP_FORMS) if k in node.items]
        if len(forms) > 1:
            self.report.add(node.line, path, f"holds {' and '.join(forms)}; give exactly one trajectory")
            return INVALID
        if "sweep" in node.items:
            return read_sweep(node.items["sweep"], node.key_lines["sweep"], join(path, "sweep"), self.report)
        if "steps" in node.items:
            return read_steps(node.items["steps"], node.key_lines["steps"], join(path, "steps"), self.report)
        if "sine" not in node.items:
            if not node.items:
                self.report.add(node.line, path, "is empty; give a CSV file name or {sine: {...}}")
            return INVALID
        sine_path, sine_line = join(path, "sine"), node.key_lines["sine"]
        sine = node.items["sine"]
        if not isinstance(sine, YMap):
            self.report.add(sine_line, sine_path, "must be a mapping with amplitude_deg and frequency_hz "
                                                  f"(optional window_s, offset_deg); got {describe_type(sine)}")
            return INVALID
        check_keys(sine, SINE_KEYS, sine_path, self.report)
        values: dict[str, Any] = {}
        for key in SINE_KEYS:
            if key not in sine.items:
                if key in ("amplitude_deg", "frequency_hz"):
                    self.report.add(sine.line, join(sine_path, key), "missing; the sine needs amplitude_deg "
                                                                     "and frequency_hz")
                    values[key] = INVALID
                continue
            args = (sine.items[key], sine.key_lines[key], join(sine_path, key), self.report)
            if key == "frequency_hz":
                values[key] = read_positive(*args, "Hz", SINE_MAX_FREQUENCY_HZ)
            elif key == "window_s":
                values[key] = read_positive(*args, "s", SINE_MAX_WINDOW_S)
            else:
                values[key] = read_number(*args)
        amplitude = values.get("amplitude_deg")
        if isinstance(amplitude, float) and amplitude < 0:
            self.report.add(sine.key_lines["amplitude_deg"], join(sine_path, "amplitude_deg"),
                            f"must not be negative, got {amplitude:g} (use offset_deg to shift the sine)")
            return INVALID
        if any(v is INVALID for v in values.values()):
            return INVALID
        return SineTrajectory(**values)

    def _read_file(self, text: str, line: int, path: str) -> Any:
        if not text.lower().endswith(".csv"):
            self.report.add(line, path, f"{text!r} is not a .csv file; give a trajectory CSV "
                                        "or an inline {sine: {...}}")
            return INVALID
        found = self._resolve(text)
        if found is None:
            self.report.add(line, path, self._not_found(text))
            return INVALID
        if found not in self._cache:
            self._cache[found] = read_table(found, text)
        table, problems = self._cache[found]
        for problem in problems:
            self.report.add(line, path, problem)
        return table if table is not None else INVALID

    def _resolve(self, text: str) -> Path | None:
        given = Path(text)
        candidates = [given] if given.is_absolute() else [self.protocol_dir / given]
        if not given.is_absolute() and len(given.parts) == 1:
            candidates.append(TRAJECTORIES_DIR / given)
        for candidate in candidates:
            if candidate.exists():
                return candidate
        return None

    def _not_found(self, text: str) -> str:
        given = Path(text)
        if given.is_absolute() or len(given.parts) > 1:
            return f"file {text!r} not found (paths are relative to the protocol's folder)"
        available = sorted(p.name for p in TRAJECTORIES_DIR.glob("*.csv")) if TRAJECTORIES_DIR.is_dir() else []
        guess = did_you_mean(given.name, available)
        hint = f"did you mean {guess!r}?" if guess else f"available: {', '.join(available) or 'none'}"
        return f"file {text!r} not found next to the protocol or in trajectories/; {hint}"
