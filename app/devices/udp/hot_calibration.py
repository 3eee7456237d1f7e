"""The calibration's per-tick conversions with every channel's constants bound once (the link's hot path).

`Calibration.sensor_si`, `command_raw`, `sensor_raw` and `command_si` (app/devices/rig.py) call one
method per channel: ten attribute lookups and calls a tick. These closures do the same arithmetic in
the same order (so the same floats and counts to the bit: tests/hardware/test_wire.py) with the
constants as locals: `deg = (sign·deg_per_count)·counts + offset_deg` (encoders), `N·m = nm_per_v·(V −
offset_v)` (gauges), `V = gain·SI + offset_v` clipped to ±output_range_v (outputs), and their inverses.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from app.devices.rig import Calibration


def _sensor_constants(cal: Calibration) -> tuple[float, ...]:
    """The sensor calibration as 20 floats: wrist deg/count (signed) and offset, the digits' three and
    three, the drums' three and three, the gauges' N·m/V ×3 and zero offsets (V) ×3."""
    w, (d0, d1, d2), (m0, m1, m2), (g0, g1, g2) = (cal.wrist_encoder, cal.digit_encoders, cal.drum_encoders,
                                                   cal.strain_gauges)
    return (w.sign * w.deg_per_count, w.offset_deg,
            *(e.sign * e.deg_per_count for e in (d0, d1, d2)), d0.offset_deg, d1.offset_deg, d2.offset_deg,
            *(e.sign * e.deg_per_count for e in (m0, m1, m2)), m0.offset_deg, m1.offset_deg, m2.offset_deg,
            g0.nm_per_v, g1.nm_per_v, g2.nm_per_v, g0.offset_v, g1.offset_v, g2.offset_v)


def _command_constants(cal: Calibration) -> tuple[float, ...]:
    """The command calibration as 8 floats: wrist amplifier gain and offset, drum drive gains ×3, offsets ×3."""
    a, (o0, o1, o2) = cal.wrist_amplifier, cal.drum_drives
    return a.gain, a.offset_v, o0.gain, o1.gain, o2.gain, o0.offset_v, o1.offset_v, o2.offset_v


def sensor_si_function(cal: Calibration) -> Callable:
    """`cal.sensor_si` bound: (wrist deg, digit deg ×3, digit N·m ×3, drum deg ×3) from counts and volts."""
    (ws, wo, ds0, ds1, ds2, do0, do1, do2, ms0, ms1, ms2, mo0, mo1, mo2,
     gk0, gk1, gk2, go0, go1, go2) = _sensor_constants(cal)

    def si(wc: int, dc0: int, dc1: int, dc2: int, mc0: int, mc1: int, mc2: int, gv0: float, gv1: float,
           gv2: float) -> tuple[float, tuple, tuple, tuple]:
        return (ws * wc + wo, (ds0 * dc0 + do0, ds1 * dc1 + do1, ds2 * dc2 + do2),
                (gk0 * (gv0 - go0), gk1 * (gv1 - go1), gk2 * (gv2 - go2)),
                (ms0 * mc0 + mo0, ms1 * mc1 + mo1, ms2 * mc2 + mo2))

    return si


def command_raw_function(cal: Calibration) -> Callable:
    """`cal.command_raw` bound: (wrist amplifier V, drum drive V ×3), clipped to ±output_range_v."""
    r = cal.output_range_v
    ag, ao, k0, k1, k2, b0, b1, b2 = _command_constants(cal)
    lo = -r

    def raw(wrist_nm: float, drum_deg: tuple[float, float, float]) -> tuple[float, tuple[float, float, float]]:
        w, v0, v1, v2 = ag * wrist_nm + ao, k0 * drum_deg[0] + b0, k1 * drum_deg[1] + b1, k2 * drum_deg[2] + b2
        return ((r if w > r else lo if w < lo else w),
                (r if v0 > r else lo if v0 < lo else v0, r if v1 > r else lo if v1 < lo else v1,
                 r if v2 > r else lo if v2 < lo else v2))

    return raw


def command_si_function(cal: Calibration) -> Callable:
    """`cal.command_si` bound (the target emulator's side): (wrist N·m, drum deg ×3) from volts."""
    ag, ao, k0, k1, k2, b0, b1, b2 = _command_constants(cal)

    def si(wrist_v: float, drum_v: tuple) -> tuple[float, tuple[float, float, float]]:
        return (wrist_v - ao) / ag, ((drum_v[0] - b0) / k0, (drum_v[1] - b1) / k1, (drum_v[2] - b2) / k2)

    return si


def sensor_raw_function(cal: Calibration) -> Callable:
    """`cal.sensor_raw` bound (the target emulator's side; the same arithmetic as `Encoder.raw` and
    `Gauge.raw`, so the same counts and volts to the bit)."""
    (ws, wo, ds0, ds1, ds2, do0, do1, do2, ms0, ms1, ms2, mo0, mo1, mo2,
     gk0, gk1, gk2, go0, go1, go2) = _sensor_constants(cal)
    floor = math.floor

    def raw(wrist_deg: float, digit_deg: tuple, torque_nm: tuple, drum_deg: tuple):  # noqa: ANN202
        return (floor((wrist_deg - wo) / ws + 0.5),
                (floor((digit_deg[0] - do0) / ds0 + 0.5), floor((digit_deg[1] - do1) / ds1 + 0.5),
                 floor((digit_deg[2] - do2) / ds2 + 0.5)),
                (floor((drum_deg[0] - mo0) / ms0 + 0.5), floor((drum_deg[1] - mo1) / ms1 + 0.5),
                 floor((drum_deg[2] - mo2) / ms2 + 0.5)),
                (torque_nm[0] / gk0 + go0, torque_nm[1] / gk1 + go1, torque_nm[2] / gk2 + go2))

    return raw
