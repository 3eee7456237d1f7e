"""The backends a rig can name: the built-in ones and those a lab registers without editing the package.

A lab's own backend is a callable `factory(*, seed, device, fit, sim_params, rig) -> Backend` that an
installed distribution registers under the `wrist_teleop.backends` entry-point group
(docs/hardware.md); `app.devices.factory.make_backend` builds it by name.
"""

from __future__ import annotations

from importlib import metadata

ENTRY_POINT_GROUP = "wrist_teleop.backends"
BUILT_IN: tuple[str, ...] = ("sim", "udp")
BACKENDS: tuple[str, ...] = BUILT_IN
"""Names accepted by `make_backend` (`--backend`) without a plugin; `available_backends()` adds plugins."""


def plugin_backends() -> dict[str, metadata.EntryPoint]:
    """The backends installed packages register under `wrist_teleop.backends` (built-in names win)."""
    try:
        eps = metadata.entry_points(group=ENTRY_POINT_GROUP)
    except Exception:  # a broken distribution's metadata must not stop the sim rig
        return {}
    return {ep.name: ep for ep in eps if ep.name not in BUILT_IN}


def available_backends() -> tuple[str, ...]:
    return BUILT_IN + tuple(sorted(plugin_backends()))
