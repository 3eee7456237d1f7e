"""The target emulator as a subprocess on 127.0.0.1 (an ephemeral port), and short protocols."""

from __future__ import annotations

import os
import re
import select
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LOOPBACK = ROOT / "rigs" / "loopback.yaml"

MIXED = """name: mixed_short
description: seated sine, position walking with haptics and ILC, torque walking (over the link)
blocks:
  - name: seated_sine
    kind: training
    posture: seated
    mode: position
    trials:
      - {name: sine, duration_s: 4, trajectory: {sine: {amplitude_deg: 15, frequency_hz: 0.5, window_s: 4}}}
  - name: position_walking
    kind: testing
    posture: walking
    mode: position
    haptics: true
    ilc: {last_s: 5}
    trials:
      - {name: passive_walking, duration_s: 12, trajectory: passive_walking.csv}
  - name: torque_walking
    kind: testing
    posture: walking
    mode: torque
    haptics: true
    trials:
      - {name: more_plantarflexion, duration_s: 6, trajectory: more_plantarflexion.csv}
"""


def seated(duration_s: float) -> str:
    return f"""name: seated_{int(duration_s)}
description: one seated sine
blocks:
  - name: seated_sine
    kind: training
    posture: seated
    mode: position
    trials:
      - {{name: sine, duration_s: {duration_s}, trajectory: {{sine: {{amplitude_deg: 15, frequency_hz: 0.5, window_s: 4}}}}}}
"""


def write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


class Emulator:
    """`teleop rig serve --port 0 ...` with its port read from its first line; `rig` is a rig file for it."""

    def __init__(self, tmp_path: Path, *args: str, rig_text: str | None = None) -> None:
        src = tmp_path / "emulator_rig.yaml"
        src.write_text(rig_text if rig_text is not None else LOOPBACK.read_text())
        self.proc = subprocess.Popen([sys.executable, "-m", "app", "rig", "serve", "--rig", str(src), "--port", "0",
                                      *args], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.lines: list[str] = []
        self._partial = b""
        first = self.wait_for(r"listening on 127\.0\.0\.1:(\d+)", 30.0)
        self.port = int(re.search(r":(\d+) ", first).group(1))
        self.rig = tmp_path / "rig.yaml"
        self.rig.write_text(LOOPBACK.read_text().replace("target_port: 47011", f"target_port: {self.port}"))

    def wait_for(self, pattern: str, timeout_s: float) -> str:
        """The first line (already read or coming) matching `pattern`; AssertionError after the timeout."""
        for line in self.lines:
            if re.search(pattern, line):
                return line
        end = time.monotonic() + timeout_s
        fd = self.proc.stdout.fileno()
        while time.monotonic() < end:
            ready, _, _ = select.select([fd], [], [], max(0.0, end - time.monotonic()))
            if not ready:
                break
            chunk = os.read(fd, 65536)
            if not chunk:
                break
            *done, self._partial = (self._partial + chunk).split(b"\n")
            lines = [raw.decode() + "\n" for raw in done]
            self.lines.extend(lines)  # all of them: a later wait may look for a line after this match
            for line in lines:
                if re.search(pattern, line):
                    return line
        raise AssertionError(f"no line matching {pattern!r}; got:\n{''.join(self.lines)}"
                             f"{self.proc.stderr.read().decode() if self.proc.poll() is not None else ''}")

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(10)

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(10)
        for f in (self.proc.stdout, self.proc.stderr):
            f.close()


def host(protocol: Path, rig: Path, out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "app", "run", str(protocol), "--rig", str(rig), "--out", str(out),
                             "--quiet", "--participant", "HW", *extra], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
