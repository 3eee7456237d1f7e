"""The trial loop's row builder: one tick's telemetry as the flat tuple `app/recording/schema.py` defines.

Compiled with the loop (app/compiled.py): the triples are C structs and the tuple is built in one go,
with no intermediate tuples; the flags become 1.0/0.0 (which the recorder turns into numbers faster
than bools). The order of the values here is the order of `schema.COLUMNS`; each column's `source`
names the field it is taken from, and a test feeds every field a distinct value and checks that
each lands in its column — so this function and the schema cannot drift apart.
"""

from __future__ import annotations

from app.core.samples import ControlOutput, RigCommand, SensorSample


def build_row(t_s: float, sensors: SensorSample, control: ControlOutput, command: RigCommand,
              target_deg: float, display_x: float, late_s: float, reference: float,
              measured: float) -> tuple[float, ...]:
    """One row: `t_s` and `late_s` from the loop's clock, `target_deg` the participant display's target
    at `display_x`, `reference`/`measured` a benchtop test's input and its rig's measurement (NaN in
    every other trial)."""
    da, dd, tau, tau_d, ma, mc = (sensors.digit_angle_deg, control.digit_desired_deg, sensors.digit_torque_nm,
                                  control.digit_torque_desired_nm, sensors.motor_angle_deg,
                                  command.motor_angle_cmd_deg)
    return (t_s, sensors.wrist_angle_deg, target_deg, command.wrist_torque_cmd_nm, control.ankle_angle_deg,
            control.ankle_desired_deg, control.ankle_torque_nm, control.ankle_torque_desired_nm,
            da[0], da[1], da[2], dd[0], dd[1], dd[2], tau[0], tau[1], tau[2], tau_d[0], tau_d[1], tau_d[2],
            ma[0], ma[1], ma[2], mc[0], mc[1], mc[2],
            control.gait_phase_pct, control.stance_phase_pct, display_x,
            1.0 if control.heel_strike else 0.0, 1.0 if control.in_stance else 0.0,
            1.0 if control.ilc_on else 0.0, 1.0 if control.haptics_on else 0.0, 1.0 if control.safe else 0.0,
            late_s, reference, measured, float(sensors.counter), sensors.t_s)
