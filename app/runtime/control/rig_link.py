"""The control process's rig: built from the rig file it was given, and the link state it reports.

`build_backend` loads `ControlConfig.rig` (a rig file; empty: the backend `ControlConfig.backend` with
the protocol's device) and, for a hardware backend, connects (the handshake) before any trial, so a
wrong address, version or rig identity is reported when the session opens (`ControlStatus.rig_error`),
not at the first Start. `link_status` turns a hardware backend's counters into a `LinkStatus` record
(sent every 100 ms during a trial and once between trials) for the experimenter's link panel.
"""

from __future__ import annotations

from dataclasses import dataclass

from app.core.params import DeviceParams
from app.runtime.control.api import ControlConfig


@dataclass(frozen=True)
class LinkStatus:
    """The hardware link as the experimenter sees it (app/ui/link_panel.py)."""

    index: int
    """The trial running (or last run); −1 before the first."""
    up: bool
    """Connected and a sensor packet within the link timeout."""
    rtt_ms: float
    """The latest round trip the target measured (NaN: none yet)."""
    packets_lost: int
    """Sensor packets lost this trial."""
    drives_enabled: bool
    """The target reports its drives enabled (status bit 0)."""
    hardware_estop: bool
    """The target's E-stop input is pressed (status bit 1)."""
    detail: str = ""
    """Why the link is down, or the target's address."""


@dataclass(frozen=True)
class LinkStats:
    """A hardware trial's link figures (`UdpBackend.link_stats`), sent just before its TrialEnd so the
    GUI's file gets the same trial attributes as `teleop run`'s."""

    index: int
    stats: dict[str, float]


@dataclass(frozen=True)
class ArmingFailed:
    """The pre-trial check refused trial `index` (app/devices/arming.py): nothing moved, no trial ran."""

    index: int
    reason: str


def load_config_rig(config: ControlConfig):  # noqa: ANN201 - a Rig or None
    """The rig file `config.rig` names, loaded (None without one); ValueError with its every problem.
    The control process and the in-process link both build their rig from it (a sim rig file's `sim:`
    parameters included)."""
    if not config.rig:
        return None
    from app.devices.rig_file import RigError, load_rig, resolve_rig_path

    try:
        return load_rig(resolve_rig_path(config.rig))
    except RigError as err:
        raise ValueError("; ".join(err.messages)) from None


def build_backend(config: ControlConfig, device: DeviceParams | None):  # noqa: ANN201 - a Backend
    """(the opened backend, the rig's name, its arming, whether it has a hardware link); raises with a
    message that says what to fix."""
    from app.devices.factory import make_backend

    rig = load_config_rig(config)
    backend = make_backend(rig.backend if rig else config.backend, seed=config.seed,
                           device=device if rig is None else (device or rig.device), fit=config.fit, rig=rig,
                           draw_participant=True)
    connect = getattr(backend, "connect", None)
    if connect is not None:
        connect()  # HandshakeError: the message names the target and what to fix
    backend.open()
    if rig is None:
        return backend, "", "", False
    return backend, rig.name, rig.arming, hasattr(backend, "link_state")


def link_status(backend, index: int) -> LinkStatus | None:  # noqa: ANN001
    """The link's state now, or None for a backend without a hardware link."""
    state = getattr(backend, "link_state", None)
    if state is None:
        return None
    up, rtt_ms, lost, drives, estop, detail = state()
    return LinkStatus(index, up, rtt_ms, lost, drives, estop, detail)
