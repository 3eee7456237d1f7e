"""The simulator's per-tick shortcuts give exactly what the straightforward computation gives.

The rig's hot path takes strides a tick-list at a time, looks encoder counts up in tables, draws
noise from C iterators and fills samples field by field; each is checked here against the plain
per-tick formula it replaces, to the bit, so that a speed-up can never quietly change a run.
"""

from __future__ import annotations

import math
import random
from dataclasses import fields

import numpy as np
import pytest
from sim_testkit import command, make

from app.core.samples import SensorSample
from app.devices.sim.gait import GaitSchedule
from app.devices.sim.loads import GroundLoads
from app.devices.sim.params import SimParams
from app.devices.sim.sensors import NormalStream, count_table


def _gait_and_loads(seed: int) -> tuple[GaitSchedule, GroundLoads]:
    from app.core.params import DeviceParams, Fit

    p = SimParams()
    gait = GaitSchedule(p.gait, random.Random(seed))
    loads = GroundLoads(p.gait, p.postures, DeviceParams(), Fit(), NormalStream(seed))
    loads.set_posture("walking")
    return gait, loads


@pytest.mark.parametrize("seed", [0, 5])
def test_walking_rows_a_stride_at_a_time_equal_the_per_tick_update(seed: int) -> None:
    dt = 0.001
    k0 = 1234  # walking starts at an arbitrary tick
    fast_gait, fast_loads = _gait_and_loads(seed)
    slow_gait, slow_loads = _gait_and_loads(seed)
    for g, ld in ((fast_gait, fast_loads), (slow_gait, slow_loads)):
        g.start(k0 * dt)
        _, in_stance, progress = g.state_at(k0 * dt)
        ld.update_walking(in_stance, progress, g.load_variation)
    rows = fast_loads.walking_ticks(fast_gait, k0 + 1, dt)
    for k in range(k0 + 1, k0 + 8000):  # ~6 strides
        _, in_stance, progress = slow_gait.advance(k * dt)
        slow_loads.update_walking(in_stance, progress, slow_gait.load_variation)
        assert next(rows) == slow_loads.row
        assert fast_gait.state_at(k * dt) == slow_gait.state_at(k * dt)
    assert fast_gait.heel_strike_times_s == slow_gait.heel_strike_times_s
    assert len(slow_gait.heel_strike_times_s) >= 5
    assert slow_gait.load_variation != (1.0, 0.0, 0.0)  # the strides did vary


def test_stride_fractions_stop_at_the_first_tick_at_or_after_the_heel_strike() -> None:
    gait, _ = _gait_and_loads(3)
    dt = 0.001
    gait.start(0.5)
    k_end, frac = gait.stride_fractions(501, dt)
    assert (k_end - 1) * dt < gait.next_heel_strike_s <= k_end * dt
    assert len(frac) == k_end - 501
    assert frac[0] == (501 * dt - gait.heel_strike_s) / gait.stride_time_s


@pytest.mark.parametrize("lo, hi", [(0.0, 85.0), (-1.3, 2.0), (-3.0, -1.0), (1.0, 3.0), (-75.0, 75.0)])
def test_count_tables_hold_step_times_count_for_every_reachable_count(lo: float, hi: float) -> None:
    q = 0.18
    iq = 1.0 / q
    table = count_table(q, iq, lo, hi)
    rng = np.random.default_rng(1)
    for x in [lo, hi, *rng.uniform(lo, hi, 5000).tolist()]:
        n = math.floor(x * iq + 0.5)
        assert table[n] == q * n


def test_normal_stream_hands_out_scaled_blocks_in_order() -> None:
    ref = np.random.Generator(np.random.PCG64(9)).standard_normal(2 * 4096)
    floats = NormalStream(9).floats(0.4)
    got = [next(floats) for _ in range(5000)]
    assert got == (0.4 * ref[:5000]).tolist()
    triples = NormalStream(9).triples(2.0)
    got3 = [next(triples) for _ in range(1366)]
    assert got3[0] == tuple((2.0 * ref[0:3]).tolist())
    assert got3[1364] == tuple((2.0 * ref[4092:4095]).tolist())
    assert got3[1365] == tuple((2.0 * ref[4096:4099]).tolist())  # a block's last number is skipped


def test_a_normal_stream_serves_one_consumer() -> None:
    stream = NormalStream(1)
    stream.floats()
    with pytest.raises(RuntimeError, match="own stream"):
        stream.triples()


def test_read_gives_a_complete_sensor_sample() -> None:
    sim = make("walking", seed=2)
    for _ in range(700):
        sim.write(command((3.0, 1.0, -2.0), 0.3))
    s = sim.read()
    names = [f.name for f in fields(SensorSample)]
    built = SensorSample(*(getattr(s, n) for n in names))
    assert built == s
    assert s.counter == 700 and s.t_s == 700 * sim.device.dt_s
    assert all(isinstance(v, tuple) for v in (s.digit_angle_deg, s.digit_torque_nm, s.motor_angle_deg))
