"""`make_backend`: the one place outside `app/devices` where a rig is named and built.

Every caller (the headless run, the control process, the in-process link, the dry-run helpers) asks
for a rig by name; adding a backend means adding it here and to `BACKENDS`.
"""

from __future__ import annotations

from app.core.params import DeviceParams, Fit
from app.devices.backend import Backend

BACKENDS: tuple[str, ...] = ("sim",)
"""Names accepted by `make_backend` (`--backend`)."""


class UnknownBackend(ValueError):
    """A backend name that is not one of `BACKENDS`."""


def make_backend(name: str, *, seed: int = 0, device: DeviceParams | None = None, fit: Fit | None = None,
                 sim_params: object | None = None) -> Backend:
    """The rig called `name`, not yet opened.

    `seed` seeds the simulated rig and participant; `device` is the device the protocol's trials run
    with (the physical constants and limits); `fit` the prosthetist's fit; `sim_params` replaces the
    simulated rig's identified parameters (`app.devices.sim.params.SimParams`), for experiments."""
    if name == "sim":
        from app.devices.sim.backend import SimBackend
        from app.devices.sim.params import SimParams

        params = sim_params if isinstance(sim_params, SimParams) else SimParams()
        return SimBackend(seed=seed, device=device or DeviceParams(), fit=fit or Fit(), params=params)
    raise UnknownBackend(f"backend {name!r}: use one of {', '.join(BACKENDS)}")
