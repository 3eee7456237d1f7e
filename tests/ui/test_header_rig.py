"""The experimenter's header names the rig the session runs on: a rig file's name (an identified
simulated twin, a real rig), or the built-in simulated rig — a rehearsal on a twin looks like one."""

from __future__ import annotations

import yaml


def test_the_header_names_the_rig_file_or_the_built_in_rig(open_gui, tmp_path):
    twin = tmp_path / "lab-twin.yaml"
    twin.write_text(yaml.safe_dump({"rig": "lab-twin", "backend": "sim", "arming": "none",
                                    "sim": {"sensors": {"strain_gauge_hysteresis_fraction": 0.1}}}), encoding="utf-8")
    on_twin = open_gui(rig=str(twin))
    assert "rig <b>lab-twin</b>" in on_twin.experimenter.header.text()
    built_in = open_gui()
    assert "rig <b>sim</b> (built-in)" in built_in.experimenter.header.text()
