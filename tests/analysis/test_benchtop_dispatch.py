"""The benchtop dispatch table: an analyser's results reach summary.json, the figures and the report."""

from __future__ import annotations

import json

import numpy as np
import pytest

from app.analysis import benchtop
from app.analysis.benchtop_result import BenchtopResult
from app.analysis.command import analyze_main
from app.analysis.frequency import sweep_response
from app.analysis.static import static_accuracy

from .fixtures import SynthSession, SynthTrial, write_session


def _first_order_analyser(path, info):
    freqs = np.arange(1.0, 10.0 + 1e-9, 1.0)
    fs, seg = 1000, 3.0
    t = np.arange(int(len(freqs) * seg * fs)) / fs
    f = freqs[np.minimum((t // seg).astype(int), len(freqs) - 1)]
    ph = np.cumsum(2 * np.pi * f / fs)
    tau = 1.0 / (2 * np.pi * 5.0)  # corner at 5 Hz: −3.01 dB there, just below −3 dB
    gain = 1.0 / np.sqrt(1.0 + (2 * np.pi * f * tau) ** 2)
    lag = np.arctan(2 * np.pi * f * tau)
    u, y = np.sin(ph), gain * np.sin(ph - lag)
    known = np.repeat(np.linspace(0.2, 1.0, 5), 3)
    return BenchtopResult(
        info=info,
        frequency_response=tuple(sweep_response(t, u, y, freqs)),
        static=static_accuracy(known, known + 0.01),
        trace=(t[:300], u[:300], y[:300]),
        units="N·m",
    )


@pytest.fixture
def registered(monkeypatch):
    monkeypatch.setitem(benchtop.ANALYSERS, "wrist_torque_response", benchtop.Analyser(_first_order_analyser))


def test_registered_benchtop_analyser_feeds_summary_figures_and_report(tmp_path, registered, capsys):
    p = str(tmp_path / "s.h5")
    write_session(
        p,
        SynthSession(
            trials=[
                SynthTrial(
                    "bench",
                    "wrist",
                    mode="wrist_torque_response",
                    posture="benchtop",
                    kind="benchtop",
                    x_axis="time",
                    duration_s=2.0,
                ),
            ]
        ),
    )
    out = tmp_path / "o"
    assert analyze_main([p, "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    rec = s["trials"][0]
    assert rec["analysis"] == "analysed"
    fr = rec["benchtop"]["frequency_response"]
    assert fr["frequency_hz"] == [float(x) for x in range(1, 11)]
    assert fr["bandwidth_hz"] == 5.0
    assert fr["magnitude_db"][4] == pytest.approx(-3.01, abs=0.02)
    assert rec["benchtop"]["static_accuracy"]["rms_error"] == pytest.approx(0.01)
    assert (out / "fig5_bode.png").stat().st_size > 0 and (out / "fig5_bode.svg").stat().st_size > 0
    assert (out / "fig5_trace_000_bench__wrist.png").stat().st_size > 0
    assert (out / "report.html").read_text().count("data:image/png;base64,") == 2
