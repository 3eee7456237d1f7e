"""The safety layer: limits every command, watches every sensor (README, "The control laws").

- wrist torque saturates at ±`Gains.wrist_torque_limit_nm` (≤ the device's 1 N·m) and is rate limited;
- motor drum commands are rate limited to the drum velocity limit and clamped to the drum range that
  keeps each digit within its reachable angles (plus the cable-stretch compensation's headroom);
- the watchdog trips on a NaN/inf reading, a stale stream (sample counter not advancing for
  `stale_ticks` ticks), a reading far out of its physical range, or a tick later than
  `overrun_limit_s`; a trip moves to the safe state *in the same tick*: wrist torque 0, each drum held
  at its last (already limited) command — the prosthesis' passive hold;
- every action is reported once as a `SafetyEvent` when it starts (saturations are edge-triggered so a
  held limit is one event, not a thousand).
"""

from __future__ import annotations

from math import isfinite

from app.core.params import DeviceParams, Gains
from app.core.samples import SafetyEvent, SensorSample, Triple

_SAT_KEYS = ("motor_sat0", "motor_sat1", "motor_sat2")
_RATE_KEYS = ("motor_rate0", "motor_rate1", "motor_rate2")


class SafetyLayer:
    def __init__(self, device: DeviceParams, gains: Gains, digit0_deg: Triple) -> None:
        dt = device.dt_s
        self.wrist_limit_nm = min(gains.wrist_torque_limit_nm, device.wrist_torque_max_nm)
        self.wrist_step_nm = gains.wrist_torque_rate_max_nm_s * dt
        self.motor_step_deg = device.motor_velocity_max_deg_s * dt
        g = device.drum_per_digit
        headroom = gains.k_c_deg_per_nm * max(device.digit_torque_max_nm) + 5.0 * g
        self.motor_min_deg = tuple(g * (device.digit_angle_min_deg - d0) - headroom for d0 in digit0_deg)
        self.motor_max_deg = tuple(g * (device.digit_angle_max_deg - d0) + headroom for d0 in digit0_deg)
        self._motor_lo_deg = tuple(m - 30.0 for m in self.motor_min_deg)
        self._motor_hi_deg = tuple(m + 30.0 for m in self.motor_max_deg)
        self.wrist_range_deg = device.wrist_range_deg + 15.0
        self.digit_lo_deg = device.digit_angle_min_deg - 5.0
        self.digit_hi_deg = device.digit_angle_max_deg + 5.0
        self.torque_hi_nm = 1.5 * max(device.digit_torque_max_nm)
        self.torque_lo_nm = -30.0
        self.stale_ticks = gains.stale_ticks
        self.overrun_limit_s = gains.overrun_limit_s
        self.events: list[SafetyEvent] = []
        self._active: set[str] = set()
        self._last_counter: int | None = None
        self._stale = 0

    # ---------------------------------------------------------------- reporting
    def report(self, t_s: float, kind: str, detail: str) -> None:
        self.events.append(SafetyEvent(t_s, kind, detail))

    def _edge(self, t_s: float, key: str, on: bool, kind: str, fmt: str, *args: object) -> None:
        """Report `kind` when `key` becomes active; `fmt % args` is only formatted then (hot path)."""
        active = self._active
        if on:
            if key not in active:
                active.add(key)
                self.report(t_s, kind, fmt % args if args else fmt)
        elif key in active:
            active.discard(key)

    # ---------------------------------------------------------------- watchdog
    def check_sensors(self, s: SensorSample) -> tuple[str, str] | None:
        """(kind, detail) of the first problem with this sample, or None when it is usable."""
        digit_deg, tau_digit_nm, drum_deg = s.digit_angle_deg, s.digit_torque_nm, s.motor_angle_deg
        wrist_deg = s.wrist_angle_deg
        # NaN and ±inf propagate through a sum (inf − inf is NaN): one test for the usual case
        if not isfinite(wrist_deg + digit_deg[0] + digit_deg[1] + digit_deg[2] + tau_digit_nm[0] + tau_digit_nm[1]
                        + tau_digit_nm[2] + drum_deg[0] + drum_deg[1] + drum_deg[2] + s.t_s) and not (
                isfinite(wrist_deg) and isfinite(digit_deg[0]) and isfinite(digit_deg[1]) and isfinite(digit_deg[2])
                and isfinite(tau_digit_nm[0]) and isfinite(tau_digit_nm[1]) and isfinite(tau_digit_nm[2])
                and isfinite(drum_deg[0]) and isfinite(drum_deg[1]) and isfinite(drum_deg[2]) and isfinite(s.t_s)):
            return ("watchdog_nan", "a sensor reads NaN or infinity")
        if self._last_counter is not None and s.counter == self._last_counter:
            self._stale += 1
            if self._stale >= self.stale_ticks:
                return ("watchdog_stale", f"sensor counter stuck at {s.counter} for {self._stale} ticks")
        else:
            self._stale = 0
        self._last_counter = s.counter
        lo_deg, hi_deg, lo_nm, hi_nm = self.digit_lo_deg, self.digit_hi_deg, self.torque_lo_nm, self.torque_hi_nm
        drum_lo_deg, drum_hi_deg = self._motor_lo_deg, self._motor_hi_deg
        wrist_range_deg = self.wrist_range_deg
        if (-wrist_range_deg <= wrist_deg <= wrist_range_deg
                and lo_deg <= digit_deg[0] <= hi_deg and lo_deg <= digit_deg[1] <= hi_deg
                and lo_deg <= digit_deg[2] <= hi_deg
                and lo_nm <= tau_digit_nm[0] <= hi_nm and lo_nm <= tau_digit_nm[1] <= hi_nm
                and lo_nm <= tau_digit_nm[2] <= hi_nm
                and drum_lo_deg[0] <= drum_deg[0] <= drum_hi_deg[0] and drum_lo_deg[1] <= drum_deg[1] <= drum_hi_deg[1]
                and drum_lo_deg[2] <= drum_deg[2] <= drum_hi_deg[2]):
            return None
        if not -wrist_range_deg <= wrist_deg <= wrist_range_deg:
            return ("watchdog_range", f"wrist angle {wrist_deg:.1f}° beyond ±{wrist_range_deg:.0f}°")
        for i in range(3):
            if not lo_deg <= digit_deg[i] <= hi_deg:
                return ("watchdog_range", f"digit {i} angle {digit_deg[i]:.1f}° outside {lo_deg:.0f}…{hi_deg:.0f}°")
            if not lo_nm <= tau_digit_nm[i] <= hi_nm:
                return ("watchdog_range", f"digit {i} torque {tau_digit_nm[i]:.1f} N·m outside "
                                          f"{lo_nm:.0f}…{hi_nm:.0f} N·m")
            if not drum_lo_deg[i] <= drum_deg[i] <= drum_hi_deg[i]:
                return ("watchdog_range", f"motor {i} angle {drum_deg[i]:.1f}° outside its drum range")
        return None

    def check_lateness(self, late_s: float) -> tuple[str, str] | None:
        if late_s > self.overrun_limit_s or not isfinite(late_s):
            return ("watchdog_overrun", f"tick {1000.0 * late_s:.1f} ms late (limit "
                                        f"{1000.0 * self.overrun_limit_s:.1f} ms)")
        return None

    # ---------------------------------------------------------------- limits
    def limit_wrist(self, t_s: float, torque_nm: float, previous_nm: float) -> float:
        """The wrist torque command within ±`wrist_limit_nm` and its rate limit (a NaN becomes 0)."""
        limit_nm = self.wrist_limit_nm
        if not isfinite(torque_nm):
            torque_nm = 0.0
        sat = torque_nm > limit_nm or torque_nm < -limit_nm
        if sat or self._active:
            self._edge(t_s, "wrist_sat", sat, "saturation", "wrist torque %+.2f N·m held at ±%.2f", torque_nm,
                       limit_nm)
        if torque_nm > limit_nm:
            torque_nm = limit_nm
        elif torque_nm < -limit_nm:
            torque_nm = -limit_nm
        step_nm = self.wrist_step_nm
        if torque_nm > previous_nm + step_nm:
            return previous_nm + step_nm
        if torque_nm < previous_nm - step_nm:
            return previous_nm - step_nm
        return torque_nm

    def limit_motors(self, t_s: float, cmd_deg: Triple, previous_deg: Triple) -> Triple:
        """The drum commands within the drum range and the velocity limit (a NaN holds the previous)."""
        step_deg = self.motor_step_deg
        lo_deg, hi_deg = self.motor_min_deg, self.motor_max_deg
        cmd0_deg, cmd1_deg, cmd2_deg = cmd_deg
        prev0_deg, prev1_deg, prev2_deg = previous_deg
        # fast path: everything finite, within range and rate, and no limit active
        if (not self._active and lo_deg[0] <= cmd0_deg <= hi_deg[0] and lo_deg[1] <= cmd1_deg <= hi_deg[1]
                and lo_deg[2] <= cmd2_deg <= hi_deg[2] and -step_deg <= cmd0_deg - prev0_deg <= step_deg
                and -step_deg <= cmd1_deg - prev1_deg <= step_deg and -step_deg <= cmd2_deg - prev2_deg <= step_deg):
            return cmd_deg
        out_deg = [0.0, 0.0, 0.0]
        for i in range(3):
            c_deg = cmd_deg[i]
            p_deg = previous_deg[i]
            if not isfinite(c_deg):
                c_deg = p_deg
            clamped = c_deg < lo_deg[i] or c_deg > hi_deg[i]
            if clamped:
                c_deg = lo_deg[i] if c_deg < lo_deg[i] else hi_deg[i]
            self._edge(t_s, _SAT_KEYS[i], clamped, "saturation", "motor %d command held at its drum range", i)
            fast = c_deg > p_deg + step_deg or c_deg < p_deg - step_deg
            self._edge(t_s, _RATE_KEYS[i], fast, "rate_limit", "motor %d command rate limited", i)
            if c_deg > p_deg + step_deg:
                c_deg = p_deg + step_deg
            elif c_deg < p_deg - step_deg:
                c_deg = p_deg - step_deg
            # the range before the rate: a previous command beyond the range (never one of ours) is
            # left at once, never followed out
            out_deg[i] = lo_deg[i] if c_deg < lo_deg[i] else (hi_deg[i] if c_deg > hi_deg[i] else c_deg)
        return (out_deg[0], out_deg[1], out_deg[2])

    def within_range(self, drum_deg: Triple) -> Triple:
        """`drum_deg` clamped to the drum command range (the first command's starting point: a drum
        read a little beyond its range, inside the watchdog's band, is held at the range's edge)."""
        lo_deg, hi_deg = self.motor_min_deg, self.motor_max_deg
        d0, d1, d2 = drum_deg
        return (lo_deg[0] if d0 < lo_deg[0] else (hi_deg[0] if d0 > hi_deg[0] else d0),
                lo_deg[1] if d1 < lo_deg[1] else (hi_deg[1] if d1 > hi_deg[1] else d1),
                lo_deg[2] if d2 < lo_deg[2] else (hi_deg[2] if d2 > hi_deg[2] else d2))

    def note_clamp(self, t_s: float, key: str, clamped: bool, detail: str) -> None:
        """A control law clamped a desired value (ankle angle, ankle or digit torque): report it once when
        the clamp starts (edge-triggered under `key`). Call it every tick, clamped or not: it decides
        itself whether there is anything to do (nearly never, so it costs a test)."""
        if clamped or self._active:
            self._edge(t_s, key, clamped, "saturation", detail)

    def drain(self) -> list[SafetyEvent]:
        ev, self.events = self.events, []
        return ev
