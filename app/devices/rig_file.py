"""Rig files (`rigs/*.yaml`): which backend, the link, the calibration of every channel, the device's
physical constants and limits, and a simulated rig's `sim:` parameters (app/devices/rig_sim.py).
Validated like protocols: every problem as `FILE:LINE: field: what is
wrong; what is allowed` (`teleop rig check RIG.yaml`).

    rig = load_rig("rigs/loopback.yaml")          # raises RigError with every message
    rig.calibration.sensor_si(...)                # raw (counts, volts) → SI, the host's side
    rig.calibration.sensor_raw(...)               # SI → raw, the emulator's side (the inverse)

Calibration conventions (docs/hardware.md §8): an encoder reads `deg = sign·deg_per_count·counts +
offset_deg`; a strain gauge `N·m = nm_per_v·(volts − offset_v)`; the wrist amplifier takes `volts =
v_per_nm·N·m + offset_v`, a drum drive `volts = v_per_deg·deg + offset_v`. Every analog output stays
within ±`output_range_v` at the device's limits (checked here).

A zero file (written by `teleop rig zero`, app/devices/rig_zero.py: `<rig stem>.zero-YYYYMMDD-HHMMSS.yaml`,
beside the rig file) overrides the gauge offsets and digit encoder offsets; the newest one is applied
when `zero: latest` (`load_rig(path, zero=False)` ignores it: the target emulator's true calibration).
"""

from __future__ import annotations

import contextlib
from dataclasses import fields, replace
from pathlib import Path
from typing import Any

import yaml

from app.core.params import DIGIT_NAMES, DeviceParams
from app.devices.rig import SIM_RIG, Calibration, Encoder, Gauge, Link, Output, Rig, RigError, Three, _clip  # noqa: F401 - re-exported
from app.devices.rig_sim import SimOverrides, describe_sim_overrides, read_sim_section
from app.protocol.errors import Report
from app.protocol.schema import (
    INVALID,
    check_keys,
    describe_type,
    join,
    read_enum,
    read_number,
    read_overrides,
    read_text,
    require_map,
)
from app.protocol.textfile import PROTOCOL_MAX_BYTES, InputFileError, read_text_file
from app.protocol.yamltree import YMap, YNode, YScalar, parse_tree
from app.shipped import shipped_dir

RIGS_DIR = shipped_dir("rigs")
"""The shipped rig files (`--rig loopback` is `rigs/loopback.yaml`)."""
BACKEND_NAMES = ("sim", "udp")
"""Backends a rig file may name; a lab's own come from the `wrist_teleop.backends` entry points."""
ARMING = ("required", "none")
TOP_KEYS = ("rig", "description", "backend", "arming", "zero", "link", "device", "calibration", "sim")
LINK_KEYS = ("target_address", "target_port", "host_address", "host_port", "sample_deadline_ms",
             "link_timeout_ms", "handshake_timeout_ms", "target_watchdog_ms")
CAL_KEYS = ("output_range_v", "wrist_encoder", "digit_encoders", "drum_encoders", "strain_gauges",
            "wrist_amplifier", "drum_drives", "aux")
ENCODER_KEYS = ("deg_per_count", "sign", "offset_deg")
GAUGE_KEYS = ("nm_per_v", "offset_v")
AMP_KEYS = ("v_per_nm", "offset_v")
DRIVE_KEYS = ("v_per_deg", "offset_v")
RIG_ID_MAX = 32


def resolve_rig_path(name_or_path: str) -> Path:
    """`loopback` → rigs/loopback.yaml; anything with a suffix or a slash is a path."""
    p = Path(name_or_path)
    if p.suffix or "/" in name_or_path or p.exists():
        return p
    return RIGS_DIR / f"{name_or_path}.yaml"


def load_rig(path: str | Path, zero: bool = True) -> Rig:
    """Load and validate one rig file; raise `RigError` with every message if it is invalid. `zero`:
    apply the newest zero file when the rig file says `zero: latest`."""
    rig, messages = _compile(Path(path), zero)
    if rig is None:
        raise RigError(messages)
    return rig


def check_rig(path: str | Path) -> list[str]:
    return _compile(Path(path))[1]


def _compile(path: Path, apply_zero_file: bool = True) -> tuple[Rig | None, list[str]]:
    report = Report(str(path))
    try:
        text = read_text_file(path, PROTOCOL_MAX_BYTES, "a rig file (rigs/*.yaml)")
    except InputFileError as exc:
        hint = "; give a rig file (rigs/*.yaml)" if str(exc).startswith("cannot read") else ""
        report.add(exc.line, "rig", f"{exc}{hint}")
        return None, report.messages
    try:
        rig = _compile_text(text, path, report, apply_zero_file)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        report.add(mark.line + 1 if mark else 1, "syntax", f"YAML syntax error: {exc.problem}; check the "
                                                         "indentation (spaces, not tabs) and the ': ' after each key")
        return None, report.messages
    except yaml.YAMLError as exc:
        report.add(1, "syntax", f"YAML error: {exc}")
        return None, report.messages
    if report or rig is None:
        return None, report.messages
    return rig, []


def _compile_text(text: str, path: Path, r: Report, apply_zero_file: bool = True) -> Rig | None:
    tree, problems = parse_tree(text)
    for p in problems:
        r.add(p.line, p.path, p.text)
    if tree is None and problems:
        return None
    if not isinstance(tree, YMap):
        r.add(1 if tree is None else tree.line, "rig", "must be a mapping with rig, backend, device and "
                                                       "(for udp) link and calibration")
        return None
    check_keys(tree, TOP_KEYS, "", r)
    name = _text(tree, "rig", "", r, required="name the rig (its identity, checked in the handshake)")
    if name is not INVALID and (len(name) > RIG_ID_MAX or not name.isascii() or not name):
        r.add(tree.key_lines["rig"], "rig", f"{name!r} must be 1–{RIG_ID_MAX} ASCII characters")
    description = _text(tree, "description", "", r) if "description" in tree.items else ""
    backend = _enum(tree, "backend", "", r, BACKEND_NAMES + _plugin_names(), "backend", "sim")
    arming = _enum(tree, "arming", "", r, ARMING, "arming", "required" if backend == "udp" else "none")
    zero = _enum(tree, "zero", "", r, ("latest", "none"), "zero setting", "none")
    device = DeviceParams()
    if "device" in tree.items:
        settings = read_overrides(tree.items["device"], tree.key_lines["device"], "device", r, DeviceParams) or {}
        with contextlib.suppress(ValueError):  # reported by read_overrides
            device = DeviceParams(**{k: s.value for k, s in settings.items()})
    link = _link(tree, r) if "link" in tree.items or backend == "udp" else Link()
    cal = _calibration(tree, r, device) if "calibration" in tree.items or backend == "udp" else Calibration()
    sim: SimOverrides | None = ()
    if "sim" in tree.items and backend is not INVALID:  # the simulated rig's parameters (rig_sim.py)
        sim = read_sim_section(tree.items["sim"], tree.key_lines["sim"], backend, r)
    if r or INVALID in (name, backend, arming, zero) or link is None or cal is None or sim is None:
        return None
    rig = Rig(name=name, description=description or "", backend=backend, arming=arming, device=device,
              link=link, calibration=cal, path=str(path), sim_overrides=sim)
    if zero == "latest" and apply_zero_file:
        rig = apply_latest_zero(rig, r)
    return rig


def _plugin_names() -> tuple[str, ...]:
    from app.devices.plugins import plugin_backends

    return tuple(plugin_backends())


def _text(node: YMap, key: str, path: str, r: Report, required: str = "") -> Any:
    if key not in node.items:
        if required:
            r.add(node.line, join(path, key), f"missing; {required}")
        return INVALID
    return read_text(node.items[key], node.key_lines[key], join(path, key), r)


def _enum(node: YMap, key: str, path: str, r: Report, allowed: tuple[str, ...], what: str, default: str) -> Any:
    if key not in node.items:
        return default
    return read_enum(node.items[key], node.key_lines[key], join(path, key), r, allowed, what)


def _number(node: YMap, key: str, path: str, r: Report, default: Any, *, integer: bool = False,
            lo: float | None = None, hi: float | None = None, nonzero: bool = False, unit: str = "") -> Any:
    if key not in node.items:
        if default is INVALID:
            r.add(node.line, join(path, key), f"missing; give {key} ({unit or 'a number'})")
        return default
    line, p = node.key_lines[key], join(path, key)
    v = read_number(node.items[key], line, p, r, integer=integer)
    if v is INVALID:
        return INVALID
    if (lo is not None and v < lo) or (hi is not None and v > hi) or (nonzero and v == 0):
        rng = f"{lo:g}–{hi:g}" if lo is not None and hi is not None else (
            f"at least {lo:g}" if lo is not None else "nonzero")
        r.add(line, p, f"{v:g} is out of range; allowed: {rng}{' ' + unit if unit else ''}")
        return INVALID
    return v


def _link(tree: YMap, r: Report) -> Link | None:
    node = require_map(tree.items.get("link", YScalar(None, tree.line)), tree.key_lines.get("link", tree.line),
                       "link", r, "link settings")
    if node is None:
        return None
    check_keys(node, LINK_KEYS, "link", r)
    d = Link()
    vals: dict[str, Any] = {}
    for key in ("target_address", "host_address"):
        vals[key] = _text(node, key, "link", r) if key in node.items else getattr(d, key)
        if vals[key] is not INVALID and not _is_address(vals[key]):
            r.add(node.key_lines[key], f"link.{key}", f"{vals[key]!r} is not an IP address; allowed: an IPv4 "
                                                      "address such as 192.168.7.1 (the dedicated link's)")
            vals[key] = INVALID
    for key in ("target_port", "host_port"):
        vals[key] = _number(node, key, "link", r, getattr(d, key), integer=True,
                            lo=1 if key == "target_port" else 0, hi=65535)
    limits = {"sample_deadline_ms": (0.5, 100.0), "link_timeout_ms": (2.0, 1000.0),
              "handshake_timeout_ms": (10.0, 60000.0), "target_watchdog_ms": (2.0, 1000.0)}
    for key, (lo, hi) in limits.items():
        vals[key] = _number(node, key, "link", r, getattr(d, key), lo=lo, hi=hi, unit="ms")
        if vals[key] is not INVALID:
            vals[key] = float(vals[key])
    if INVALID in vals.values():
        return None
    if vals["sample_deadline_ms"] >= vals["link_timeout_ms"]:
        r.add(node.key_lines.get("sample_deadline_ms", node.line), "link.sample_deadline_ms",
              f"{vals['sample_deadline_ms']:g} ms must be below link_timeout_ms ({vals['link_timeout_ms']:g} ms)")
        return None
    return Link(**vals)


def _is_address(text: str) -> bool:
    import ipaddress

    try:
        ipaddress.ip_address(text)
        return True
    except ValueError:
        return False


def _per_digit(node: YMap, key: str, path: str, r: Report, reader) -> Three | None:  # noqa: ANN001
    child = node.items.get(key)
    if child is None:
        r.add(node.line, join(path, key), f"missing; give {', '.join(DIGIT_NAMES)}")
        return None
    m = require_map(child, node.key_lines[key], join(path, key), r, "one entry per digit")
    if m is None:
        return None
    check_keys(m, DIGIT_NAMES, join(path, key), r)
    out = []
    for name in DIGIT_NAMES:
        if name not in m.items:
            r.add(m.line, join(join(path, key), name), f"missing; every digit needs a calibration "
                                                       f"({', '.join(DIGIT_NAMES)})")
            out.append(None)
            continue
        out.append(reader(m.items[name], m.key_lines[name], join(join(path, key), name)))
    return None if None in out else (out[0], out[1], out[2])


def _calibration(tree: YMap, r: Report, device: DeviceParams) -> Calibration | None:
    node = require_map(tree.items.get("calibration", YScalar(None, tree.line)),
                       tree.key_lines.get("calibration", tree.line), "calibration", r, "calibration channels")
    if node is None:
        return None
    check_keys(node, CAL_KEYS, "calibration", r)
    path = "calibration"

    def entry(child: YNode, line: int, p: str, keys: tuple[str, ...]) -> YMap | None:
        m = require_map(child, line, p, r, f"{', '.join(keys)}")
        if m is not None:
            check_keys(m, keys, p, r)
        return m

    def encoder(child: YNode, line: int, p: str) -> Encoder | None:
        m = entry(child, line, p, ENCODER_KEYS)
        if m is None:
            return None
        dpc = _number(m, "deg_per_count", p, r, INVALID, lo=1e-9, hi=360.0, unit="deg per count")
        sign = _number(m, "sign", p, r, 1, integer=True)
        if sign is not INVALID and sign not in (1, -1):
            r.add(m.key_lines["sign"], join(p, "sign"), f"{sign} is not a sign; allowed: 1 or -1")
            sign = INVALID
        off = _number(m, "offset_deg", p, r, 0.0)
        return None if INVALID in (dpc, sign, off) else Encoder(float(dpc), int(sign), float(off))

    def gauge(child: YNode, line: int, p: str) -> Gauge | None:
        m = entry(child, line, p, GAUGE_KEYS)
        if m is None:
            return None
        g = _number(m, "nm_per_v", p, r, INVALID, nonzero=True, unit="N·m per V")
        off = _number(m, "offset_v", p, r, 0.0)
        return None if INVALID in (g, off) else Gauge(float(g), float(off))

    def output(keys: tuple[str, str], limit: float, what: str):  # noqa: ANN202
        def read(child: YNode, line: int, p: str) -> Output | None:
            m = entry(child, line, p, keys)
            if m is None:
                return None
            g = _number(m, keys[0], p, r, INVALID, nonzero=True, unit=keys[0].replace("_per_", " per "))
            off = _number(m, "offset_v", p, r, 0.0)
            if INVALID in (g, off) or rng is INVALID:
                return None
            worst = abs(g) * limit + abs(off)
            if worst > rng:
                r.add(m.key_lines[keys[0]], join(p, keys[0]),
                      f"{worst:g} V at the device's {limit:g} {what} exceeds the outputs' ±{rng:g} V; allowed: "
                      f"|{keys[0]}|·{limit:g} + |offset_v| ≤ output_range_v")
                return None
            return Output(float(g), float(off))
        return read

    rng = _number(node, "output_range_v", path, r, 10.0, lo=0.1, hi=100.0, unit="V")
    wrist = None
    if "wrist_encoder" in node.items:
        wrist = encoder(node.items["wrist_encoder"], node.key_lines["wrist_encoder"], join(path, "wrist_encoder"))
    else:
        r.add(node.line, join(path, "wrist_encoder"), "missing; give deg_per_count, sign and offset_deg")
    digits = _per_digit(node, "digit_encoders", path, r, encoder)
    drums = _per_digit(node, "drum_encoders", path, r, encoder)
    gauges = _per_digit(node, "strain_gauges", path, r, gauge)
    amp = None
    if "wrist_amplifier" in node.items:
        amp = output(AMP_KEYS, device.wrist_torque_max_nm, "N·m")(
            node.items["wrist_amplifier"], node.key_lines["wrist_amplifier"], join(path, "wrist_amplifier"))
    else:
        r.add(node.line, join(path, "wrist_amplifier"), "missing; give v_per_nm and offset_v")
    drum_span = max(abs(device.digit_angle_min_deg), abs(device.digit_angle_max_deg)) * device.drum_per_digit
    drives = _per_digit(node, "drum_drives", path, r, output(DRIVE_KEYS, drum_span, "deg of drum"))
    aux = Calibration().aux
    if "aux" in node.items:
        aux = gauge(node.items["aux"], node.key_lines["aux"], join(path, "aux"))
    if None in (wrist, digits, drums, gauges, amp, drives, aux) or rng is INVALID:
        return None
    return Calibration(wrist, digits, drums, gauges, amp, drives, aux, float(rng))  # type: ignore[arg-type]


# --- `teleop rig zero` files ----------------------------------------------------------------------
ZERO_GLOB = "{stem}.zero-*.yaml"


def zero_files(rig_path: str | Path) -> list[Path]:
    p = Path(rig_path)
    return sorted(p.parent.glob(ZERO_GLOB.format(stem=p.stem)))


def apply_zero(rig: Rig, zero: dict[str, Any], source: str = "") -> Rig:
    """The rig with a zero file's gauge offsets (V) and encoder offsets (deg) applied."""
    cal = rig.calibration
    g = tuple(replace(cal.strain_gauges[i], offset_v=float(zero["gauge_offset_v"][n]))
              for i, n in enumerate(DIGIT_NAMES))
    d = tuple(replace(cal.digit_encoders[i], offset_deg=float(zero["digit_offset_deg"][n]))
              for i, n in enumerate(DIGIT_NAMES))
    return replace(rig, calibration=replace(cal, strain_gauges=g, digit_encoders=d), zero_file=source)


def apply_latest_zero(rig: Rig, r: Report | None = None) -> Rig:
    files = zero_files(rig.path)
    if not files:
        return rig
    latest = files[-1]
    try:
        data = yaml.safe_load(latest.read_text(encoding="utf-8"))
        return apply_zero(rig, data, str(latest))
    except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError) as exc:
        if r is not None:
            r.add(1, "zero", f"{latest}: unreadable zero file ({type(exc).__name__}: {exc}); delete it or run "
                             "`teleop rig zero` again")
        return rig


def describe_rig(rig: Rig) -> str:
    lines = [f"rig {rig.name!r} ({rig.backend}; arming {rig.arming}): {rig.description}".rstrip(": ")]
    if rig.backend == "udp":
        k = rig.link
        lines.append(f"  link: host {k.host_address}:{k.host_port or 'any'} ↔ target {k.target_address}:"
                     f"{k.target_port}; sample deadline {k.sample_deadline_ms:g} ms, link timeout "
                     f"{k.link_timeout_ms:g} ms, target watchdog {k.target_watchdog_ms:g} ms")
    dev = ", ".join(f"{f.name}={getattr(rig.device, f.name):g}" for f in fields(rig.device))
    lines.append(f"  device: {dev}")
    if rig.zero_file:
        lines.append(f"  zero: {rig.zero_file}")
    lines += describe_sim_overrides(rig.sim_overrides)
    return "\n".join(lines)


__all__ = ["Calibration", "Encoder", "Gauge", "Link", "Output", "Rig", "RigError", "SIM_RIG", "check_rig",
           "describe_rig", "describe_type", "load_rig", "resolve_rig_path"]
