"""Per row, the target's clock (`target_tick`, `target_time_s`): over UDP they are the emulator's own
ticks (its log names the tick of each event), with the sim rig they are the simulated rig's."""

from __future__ import annotations

import re
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.cli import main

from .link_helpers import seated, write


def _run(capsys, protocol: Path, rig_args: list[str], out: Path) -> tuple[int, Path, str]:
    rc = main(["run", str(protocol), *rig_args, "--out", str(out), "--quiet", "--participant", "HW"])
    cap = capsys.readouterr()
    return rc, Path(cap.out.strip().splitlines()[-1]), cap.err


def _clock(path: Path) -> dict[str, np.ndarray]:
    with h5py.File(path, "r") as f:
        (g,) = f["trials"].values()
        return {"tick": g["target_tick"][:], "time_s": g["target_time_s"][:], "units": g["target_tick"].attrs["units"],
                "time_units": g["target_time_s"].attrs["units"], "stale": float(g.attrs["link_stale_ticks"])
                if "link_stale_ticks" in g.attrs else 0.0, "lost": float(g.attrs.get("link_packets_lost", 0.0)),
                "safe": g["safe"][:]}


def test_over_udp_the_rows_carry_the_emulators_ticks_from_arming_to_the_estop(tmp_path, emulator, capsys):
    emu = emulator("--lockstep", "--estop-at", "1.2", "--seed", "8")
    rc, path, err = _run(capsys, write(tmp_path, "s.yaml", seated(3)), ["--rig", str(emu.rig)], tmp_path / "out")
    assert rc == 3, err
    armed = int(re.match(r"tick (\d+) ", emu.wait_for(r"drives enabled \(armed by the host\)", 5.0)).group(1))
    pressed = int(re.match(r"tick (\d+) ", emu.wait_for(r"drives disabled.*hardware E-stop", 5.0)).group(1))
    c = _clock(path)
    assert c["units"] == "tick" and c["time_units"] == "s"
    assert c["tick"][0] == armed  # the first row is the sample the arming command answered
    assert c["tick"][-1] == pressed  # the last row is the sample that carried the E-stop bit
    assert np.array_equal(np.diff(c["tick"]), np.ones(len(c["tick"]) - 1))  # no faults: one tick per row
    assert pressed == pytest.approx(1200, abs=2)  # the emulator's clock: tick × 1 ms from its start
    assert np.array_equal(c["time_s"], c["tick"] * 0.001)


def test_over_a_lossy_link_a_lost_sample_repeats_its_tick_and_the_next_skips_one(tmp_path, emulator, capsys):
    emu = emulator("--lockstep", "--drop", "0.01", "--seed", "9")
    rc, path, err = _run(capsys, write(tmp_path, "s.yaml", seated(3)), ["--rig", str(emu.rig)], tmp_path / "out")
    assert rc == 0, err
    c = _clock(path)
    steps = np.diff(c["tick"])
    assert set(np.unique(steps)) <= {0.0, 1.0, 2.0, 3.0}
    assert int((steps == 0).sum()) == c["stale"] >= 1  # a stale row repeats the previous sample's tick
    assert int((steps - 1)[steps > 1].sum()) == c["lost"]  # and the skipped ticks are the lost packets
    assert np.array_equal(c["time_s"], c["tick"] * 0.001)


def test_the_sim_rig_fills_its_own_tick_and_time(tmp_path, capsys):
    rc, path, err = _run(capsys, write(tmp_path, "s.yaml", seated(2)), ["--backend", "sim", "--seed", "1"],
                         tmp_path / "out")
    assert rc == 0, err
    c = _clock(path)
    assert len(c["tick"]) == 2000
    assert np.array_equal(np.diff(c["tick"]), np.ones(1999))
    assert np.allclose(c["time_s"], c["tick"] * 0.001, rtol=0, atol=1e-9)
