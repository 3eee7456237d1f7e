"""`make_backend`: the one place outside `app/devices` where a rig is named and built.

Every caller (the headless run, the control process, the in-process link, the dry-run helpers) asks
for a rig by name: `sim` (the simulated rig), `udp` (a real-time target over wire protocol v1, or the
emulator `teleop rig serve`; it needs the rig file), or a lab's own backend registered under the
`wrist_teleop.backends` entry-point group (docs/hardware.md §9): the entry point names a callable
`factory(*, seed, device, fit, sim_params, rig) -> Backend`.
"""

from __future__ import annotations

from app.core.params import DeviceParams, Fit
from app.devices.backend import Backend
from app.devices.plugins import BACKENDS, BUILT_IN, ENTRY_POINT_GROUP, available_backends, plugin_backends

__all__ = ["BACKENDS", "BUILT_IN", "ENTRY_POINT_GROUP", "UnknownBackend", "available_backends", "make_backend",
           "plugin_backends"]

class UnknownBackend(ValueError):
    """A backend name that is not one of `available_backends()`."""


def make_backend(name: str, *, seed: int = 0, device: DeviceParams | None = None, fit: Fit | None = None,
                 sim_params: object | None = None, rig: object | None = None,
                 draw_participant: bool = False) -> Backend:
    """The rig called `name`, not yet opened.

    `seed` seeds the simulated rig and participant; `device` is the device the protocol's trials run
    with (the physical constants and limits); `fit` the prosthetist's fit; `sim_params` replaces the
    simulated rig's identified parameters (`app.devices.sim.params.SimParams`), for experiments; `rig`
    is the rig file (`app.devices.rig_file.Rig`), required by `udp`; for `sim` its `sim:` section
    (`Rig.sim_overrides`) is put on top of the simulated rig's parameters, whichever they are
    (`app.devices.rig_sim.apply_sim_overrides`). `draw_participant`: without `sim_params`, the
    simulated participant is the one `seed` draws from the population (app/devices/sim/population.py),
    as in `teleop run --seed N`; otherwise the default participant."""
    if name == "sim":
        from app.devices.sim.backend import SimBackend
        from app.devices.sim.params import SimParams

        if isinstance(sim_params, SimParams):
            params = sim_params
        elif draw_participant:
            from app.devices.sim.population import draw_participant as draw

            params = draw(seed)[0]
        else:
            params = SimParams()
        if rig is not None:  # a sim rig file's `sim:` section: that rig's parameters on top
            from app.devices.rig_sim import apply_sim_overrides

            params = apply_sim_overrides(params, rig)
        return SimBackend(seed=seed, device=device or DeviceParams(), fit=fit or Fit(), params=params)
    if name == "udp":
        from app.devices.rig_file import Rig
        from app.devices.udp.backend import UdpBackend

        if not isinstance(rig, Rig):
            raise UnknownBackend("backend 'udp' needs a rig file: --rig RIG.yaml (e.g. rigs/loopback.yaml)")
        return UdpBackend(rig, device=device or rig.device)
    plugins = plugin_backends()
    if name in plugins:
        factory = plugins[name].load()
        return factory(seed=seed, device=device, fit=fit, sim_params=sim_params, rig=rig)
    raise UnknownBackend(f"backend {name!r}: use one of {', '.join(available_backends())}")
