"""The `sim:` section of a rig file: the physical parameters of a *simulated* rig (`backend: sim`).

A rig file written by `teleop identify` (or by hand) names the values identified on a rig's benchtop
tests, so that `teleop run … --rig R.yaml` and `teleop gui --rig R.yaml` simulate *that* rig:

    backend: sim
    sim:
      prosthesis: {cable_stiffness_n_per_m: 3.1e5, servo_natural_frequency_hz: 55}
      sensors: {strain_gauge_hysteresis_fraction: 0.12, strain_gauge_gain_heel: 1.04}
      wrist: {torque_constant_error: -0.021, motor_friction_nm: 9.0e-4}

Groups are the `SimParams` groups that describe the rig: `prosthesis` (ProsthesisSimParams: drums,
cables, digits), `sensors` (SensorSimParams: encoders and gauges) and, of `wrist` (WristSimParams),
only the exoskeleton's own fields (`WRIST_RIG_FIELDS`). The participant (the hand's inertia, the
wrist's impedance, lags, noise, learning: the rest of `wrist`, and the walker of `gait`/`postures`)
is not the rig's: it comes from `--seed` (the population draw) and `--participant-state`. Every
value is checked by its dataclass's own validation, each problem a `FILE:LINE: sim.group.field:`
message. `apply_sim_overrides(params, rig)` puts them on top of the participant's `SimParams`.
"""

from __future__ import annotations

from dataclasses import fields, replace
from typing import Any

from app.devices.sim.params import ProsthesisSimParams, SensorSimParams, SimParams, WristSimParams
from app.protocol.errors import Report, did_you_mean
from app.protocol.schema import INVALID, Setting, check_params, join, read_bool, read_number, require_map
from app.protocol.yamltree import YNode, YScalar

SimValue = float | int | bool | None
"""One override: a float, an int (`digit_substeps`), a bool (`digit_dynamics`), or None (an optional
field such as a gauge gain left to the per-seed draw)."""
SimOverrides = tuple[tuple[str, tuple[tuple[str, SimValue], ...]], ...]
"""`Rig.sim_overrides`: ((group, ((field, value), …)), …) in the file's order; hashable and frozen."""

SIM_GROUPS: dict[str, type] = {"prosthesis": ProsthesisSimParams, "sensors": SensorSimParams,
                               "wrist": WristSimParams}
"""The `sim:` groups: each is the `SimParams` attribute of that name."""
WRIST_RIG_FIELDS: tuple[str, ...] = ("exo_inertia_kg_m2", "motor_rotor_inertia_kg_m2", "motor_friction_nm",
                                     "joint_viscous_nm_s_per_rad", "torque_constant_error", "torque_ripple_fraction")
"""The wrist exoskeleton's own fields of WristSimParams (the ones its benchtop rigs use: no hand in it)."""
SIM_RIG_FIELDS: dict[str, tuple[str, ...]] = {
    "prosthesis": tuple(f.name for f in fields(ProsthesisSimParams)),
    "sensors": tuple(f.name for f in fields(SensorSimParams)),
    "wrist": WRIST_RIG_FIELDS,
}
"""The fields a rig file's `sim:` may set, per group."""
PARTICIPANT_GROUPS: tuple[str, ...] = ("gait", "postures")
"""SimParams groups that are the participant's (the walker, standing and sitting)."""
_PARTICIPANT = ("the simulated participant comes from --seed (drawn from the population, "
                "docs/simulation.md) and --participant-state, not from the rig file")


def read_sim_section(node: YNode, line: int, backend: str, r: Report) -> SimOverrides | None:
    """The overrides of a `sim:` mapping, or None when it is unusable (every problem reported)."""
    if backend != "sim":
        r.add(line, "sim", f"allowed only with backend: sim (this rig's backend is {backend}); the simulated "
                           "rig's parameters describe no hardware: remove the section or set backend: sim")
        return None
    mapping = require_map(node, line, "sim", r, f"groups ({', '.join(SIM_GROUPS)})")
    if mapping is None:
        return None
    out: list[tuple[str, tuple[tuple[str, SimValue], ...]]] = []
    ok = True
    for group, child in mapping.items.items():
        gline, gpath = mapping.key_lines[group], join("sim", group)
        if group not in SIM_GROUPS:
            if group in PARTICIPANT_GROUPS:
                why = f"is the participant's (the walker's loads and timing), not the rig's: {_PARTICIPANT}"
            else:
                guess = did_you_mean(group, tuple(SIM_GROUPS))
                why = f"unknown group {group!r}" + (f" (did you mean {guess!r}?)" if guess else "")
            r.add(gline, gpath, f"{why}; allowed: {', '.join(SIM_GROUPS)}")
            ok = False
            continue
        settings = _read_group(child, gline, group, r)
        if settings is None:
            ok = False
            continue
        out.append((group, tuple((k, s.value) for k, s in settings.items())))
    return tuple(out) if ok else None


def _read_group(node: YNode, line: int, group: str, r: Report) -> dict[str, Setting] | None:
    cls = SIM_GROUPS[group]
    path = join("sim", group)
    m = require_map(node, line, path, r, f"{cls.__name__} fields")
    if m is None:
        return None
    allowed = SIM_RIG_FIELDS[group]
    types = {f.name: str(f.type) for f in fields(cls)}
    settings: dict[str, Setting] = {}
    ok = True
    for key, child in m.items.items():
        kline, kpath = m.key_lines[key], join(path, key)
        if key not in allowed:
            if key in types:  # a WristSimParams field of the participant's
                why = (f"{key!r} is the participant's (their hand, wrist and control, and what they see), not "
                       f"the exoskeleton's: {_PARTICIPANT}")
            else:
                guess = did_you_mean(key, allowed)
                why = f"unknown field {key!r}" + (f" (did you mean {guess!r}?)" if guess else "")
            r.add(kline, kpath, f"{why}; allowed in {path}: {', '.join(allowed)}")
            ok = False
            continue
        value = _read_value(child, kline, kpath, types[key], r)
        if value is INVALID:
            ok = False
            continue
        settings[key] = Setting(value, kline, kpath)
    if settings and check_params(cls, settings, r):  # the dataclass's own validation, at each field
        return None
    return settings if ok else None


def _read_value(node: YNode, line: int, path: str, type_name: str, r: Report) -> Any:
    if type_name == "bool":
        return read_bool(node, line, path, r)
    if "None" in type_name and isinstance(node, YScalar) and node.value is None:
        return None
    return read_number(node, line, path, r, integer=type_name == "int")


def sim_overrides_dict(overrides: SimOverrides) -> dict[str, dict[str, SimValue]]:
    """{group: {field: value}} (for JSON: the session file's `rig_sim_json`, `teleop rig check`)."""
    return {group: dict(items) for group, items in overrides}


def sim_overrides_json(rig: object | None) -> str:
    """The session file's root attribute `rig_sim_json`: the rig file's `sim:` section as JSON
    {group: {field: value}} (null: a gauge gain left to the per-seed draw); "" without one."""
    overrides: SimOverrides = getattr(rig, "sim_overrides", ()) or ()
    if not overrides:
        return ""
    import json

    return json.dumps(sim_overrides_dict(overrides), sort_keys=True)


def apply_sim_overrides(params: SimParams, rig: object | None) -> SimParams:
    """`params` with the rig file's `sim:` values put on top, group by group (`dataclasses.replace`,
    which validates again); unchanged for no rig or a rig without a `sim:` section."""
    overrides: SimOverrides = getattr(rig, "sim_overrides", ()) or ()
    for group, items in overrides:
        params = replace(params, **{group: replace(getattr(params, group), **dict(items))})
    return params


def describe_sim_overrides(overrides: SimOverrides) -> list[str]:
    """`teleop rig check`'s lines for the `sim:` section (none without one)."""
    if not overrides:
        return []
    lines = ["  sim (on top of the participant's parameters):"]
    for group, items in overrides:
        text = ", ".join(f"{k}={_show(v)}" for k, v in items) or "(nothing set)"
        lines.append(f"    {group}: {text}")
    return lines


def _show(v: SimValue) -> str:
    if v is None:
        return "null (drawn per seed)"
    if isinstance(v, bool):
        return str(v).lower()
    return f"{v:g}"


__all__ = ["PARTICIPANT_GROUPS", "SIM_GROUPS", "SIM_RIG_FIELDS", "WRIST_RIG_FIELDS", "SimOverrides", "SimValue",
           "apply_sim_overrides", "describe_sim_overrides", "read_sim_section", "sim_overrides_dict",
           "sim_overrides_json"]
