"""Run one trial in memory against the simulated rig: for tests, benchmarks and quick experiments."""

from __future__ import annotations

from app.core.params import DeviceParams, Fit, Gains
from app.protocol.spec import TableTrajectory, TrialSpec
from app.runtime.clock import VirtualClock
from app.runtime.memory import MemorySink
from app.runtime.trial import StopRequest, TrialResult, run_trial
from app.shipped import shipped_dir

TRAJECTORIES = shipped_dir("trajectories")


def trajectory(name: str) -> TableTrajectory:
    """A shipped trajectory CSV by file name (e.g. `passive_walking.csv`)."""
    from app.protocol.csvtable import read_table

    loaded, problems = read_table(TRAJECTORIES / name, name)
    if loaded is None:
        raise ValueError("; ".join(problems))
    return loaded.table


def walking_spec(mode: str = "position", haptics: bool = True, duration_s: float = 300.0,
                 ilc_last_s: float | None = 90.0, traj: str | None = None, gains: Gains | None = None,
                 device: DeviceParams | None = None) -> TrialSpec:
    """A walking trial like the paper's testing trials (position: ILC for the last 90 s)."""
    if traj is None:
        traj = "passive_walking.csv" if mode == "position" else "more_plantarflexion.csv"
    t = trajectory(traj)
    return TrialSpec(block="test", trial=traj.removesuffix(".csv"), kind="testing", posture="walking", mode=mode,
                     haptics=haptics, x_axis=t.x_axis, trajectory=t, duration_s=duration_s,
                     ilc_last_s=ilc_last_s if mode == "position" else None,
                     gains=gains or Gains(), device=device or DeviceParams())


def simulate(spec: TrialSpec, seed: int = 0, fit: Fit | None = None, sim_params=None,
             sink=None, clock=None) -> tuple[MemorySink, TrialResult, object]:
    """Run `spec` on a fresh simulated rig; returns (the sink with every row, the result, the backend).
    `clock`: the trial loop's (default: virtual, as fast as it goes; a `PacedClock` paces it)."""
    from app.devices.factory import make_backend

    fit = fit or Fit()
    backend = make_backend("sim", seed=seed, device=spec.device, fit=fit, sim_params=sim_params)
    sink = sink or MemorySink()
    backend.open()
    try:
        result = run_trial(0, spec, backend, fit, sink, clock or VirtualClock(), StopRequest())
    finally:
        backend.close()
    return sink, result, backend
