"""A rig as the host knows it: the link to its real-time target, the calibration of every channel
(raw counts and volts ↔ SI units), and the device's physical constants and limits. Loaded and
validated from a rig file by `app/devices/rig_file.py`; conventions in docs/hardware.md.

Calibration conventions: an encoder reads `deg = sign·deg_per_count·counts + offset_deg`; a strain
gauge `N·m = nm_per_v·(volts − offset_v)`; the wrist amplifier takes `volts = v_per_nm·N·m +
offset_v`, a drum drive `volts = v_per_deg·deg + offset_v`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

from app.core.params import DeviceParams


class RigError(Exception):
    """A rig file is invalid; `messages` holds every problem, `FILE:LINE: field.path: what; allowed`."""

    def __init__(self, messages: list[str]) -> None:
        super().__init__("\n".join(messages))
        self.messages = list(messages)


# --- the calibration ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Encoder:
    deg_per_count: float
    sign: int = 1
    offset_deg: float = 0.0

    def si(self, counts: int) -> float:
        return self.sign * self.deg_per_count * counts + self.offset_deg

    def raw(self, deg: float) -> int:
        return int(math.floor((deg - self.offset_deg) / (self.sign * self.deg_per_count) + 0.5))


@dataclass(frozen=True)
class Gauge:
    nm_per_v: float
    offset_v: float = 0.0

    def si(self, volts: float) -> float:
        return self.nm_per_v * (volts - self.offset_v)

    def raw(self, nm: float) -> float:
        return nm / self.nm_per_v + self.offset_v


@dataclass(frozen=True)
class Output:
    """An analog output: volts = gain·SI + offset_v (wrist amplifier: V/N·m; drum drive: V/deg)."""

    gain: float
    offset_v: float = 0.0

    def raw(self, si: float) -> float:
        return self.gain * si + self.offset_v

    def si(self, volts: float) -> float:
        return (volts - self.offset_v) / self.gain


Three = tuple[Any, Any, Any]


@dataclass(frozen=True)
class Calibration:
    """Raw ↔ SI for every channel. Digit order: heel, lateral toe, medial toe."""

    wrist_encoder: Encoder = Encoder(0.18)
    digit_encoders: Three = (Encoder(0.18), Encoder(0.18), Encoder(0.18))
    drum_encoders: Three = (Encoder(360.0 / 8192.0),) * 3
    strain_gauges: Three = (Gauge(20.0), Gauge(20.0), Gauge(20.0))
    wrist_amplifier: Output = Output(5.0)
    drum_drives: Three = (Output(0.05), Output(0.05), Output(0.05))
    aux: Gauge = Gauge(1.0)
    output_range_v: float = 10.0

    # the host's side
    def sensor_si(self, wrist_counts: int, digit_counts: tuple[int, int, int], drum_counts: tuple[int, int, int],
                  gauge_v: tuple[float, float, float]) -> tuple[float, tuple, tuple, tuple]:
        """(wrist deg, digit deg ×3, digit N·m ×3, drum deg ×3) from counts and volts."""
        d, m, g = self.digit_encoders, self.drum_encoders, self.strain_gauges
        return (self.wrist_encoder.si(wrist_counts),
                (d[0].si(digit_counts[0]), d[1].si(digit_counts[1]), d[2].si(digit_counts[2])),
                (g[0].si(gauge_v[0]), g[1].si(gauge_v[1]), g[2].si(gauge_v[2])),
                (m[0].si(drum_counts[0]), m[1].si(drum_counts[1]), m[2].si(drum_counts[2])))

    def command_raw(self, wrist_nm: float, drum_deg: tuple[float, float, float]) -> tuple[float, tuple]:
        """(wrist amplifier V, drum drive V ×3), clipped to ±output_range_v."""
        r = self.output_range_v
        dd = self.drum_drives
        return (_clip(self.wrist_amplifier.raw(wrist_nm), r),
                (_clip(dd[0].raw(drum_deg[0]), r), _clip(dd[1].raw(drum_deg[1]), r), _clip(dd[2].raw(drum_deg[2]), r)))

    # the target emulator's side (the inverse)
    def sensor_raw(self, wrist_deg: float, digit_deg: tuple, torque_nm: tuple, drum_deg: tuple
                   ) -> tuple[int, tuple[int, int, int], tuple[int, int, int], tuple[float, float, float]]:
        d, m, g = self.digit_encoders, self.drum_encoders, self.strain_gauges
        return (self.wrist_encoder.raw(wrist_deg),
                (d[0].raw(digit_deg[0]), d[1].raw(digit_deg[1]), d[2].raw(digit_deg[2])),
                (m[0].raw(drum_deg[0]), m[1].raw(drum_deg[1]), m[2].raw(drum_deg[2])),
                (g[0].raw(torque_nm[0]), g[1].raw(torque_nm[1]), g[2].raw(torque_nm[2])))

    def command_si(self, wrist_v: float, drum_v: tuple) -> tuple[float, tuple[float, float, float]]:
        dd = self.drum_drives
        return self.wrist_amplifier.si(wrist_v), (dd[0].si(drum_v[0]), dd[1].si(drum_v[1]), dd[2].si(drum_v[2]))


def _clip(v: float, r: float) -> float:
    return r if v > r else -r if v < -r else v


# --- the rig ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Link:
    target_address: str = "127.0.0.1"
    target_port: int = 47011
    host_address: str = "127.0.0.1"
    host_port: int = 0
    """0: any free port."""
    sample_deadline_ms: float = 2.0
    """How long the host waits for the next SENSOR after the previous one before it reuses that sample."""
    link_timeout_ms: float = 20.0
    """No SENSOR for this long: the link is lost (the trial ends `interrupted`)."""
    handshake_timeout_ms: float = 2000.0
    target_watchdog_ms: float = 50.0
    """The target's own watchdog: no valid command for this long → drives disabled, wrist torque 0."""


@dataclass(frozen=True)
class Rig:
    name: str
    """The rig's identity (sent in the handshake; at most 32 ASCII characters)."""
    description: str = ""
    backend: str = "sim"
    arming: str = "none"
    device: DeviceParams = field(default_factory=DeviceParams)
    link: Link = field(default_factory=Link)
    calibration: Calibration = field(default_factory=Calibration)
    path: str = ""
    zero_file: str = ""
    """The `teleop rig zero` file applied, if any."""
    sim_overrides: tuple[tuple[str, tuple[tuple[str, float | int | bool | None], ...]], ...] = ()
    """The `sim:` section (`backend: sim` only): ((group, ((field, value), …)), …), the simulated rig's
    physical parameters put on top of the participant's (app/devices/rig_sim.py `apply_sim_overrides`);
    empty: the built-in values."""

    def with_target_port(self, port: int) -> Rig:
        return replace(self, link=replace(self.link, target_port=port))


SIM_RIG = Rig(name="sim", description="the simulated rig (built in)")
"""The rig when none is named: the simulated one with the built-in device (`rigs/sim.yaml` says the same)."""
