# yaml-language-server: $schema=protocol.schema.json
# Loaded-cable test: identifies k_c of Eq. 1 (an addition to the paper's five Sec. IV tests; the paper
# names k_c, Table I, but not how it was found). The prosthesis emulator holds its neutral pose while
# known torques of 0-60 N·m, the range a toe carries in walking, hang at every digit; per steady step
# the analysis fits drum command minus (r_d/r_pm)*digit angle against the gauge torque: the slope is
# the k_c the hardware needs (app/analysis/cable.py), whatever k_c the test itself runs with.
#   teleop run protocols/benchtop_cable_loading.yaml --backend sim --seed 1
#   teleop analyze <the session file>          -> "k_c estimate ..." in the benchtop notes
# The walking protocols (day1_torque_control.yaml, day2_position_control.yaml) use the value so found.

name: benchtop_cable_loading
description: >
  Loaded-cable identification of the cable compensation k_c (Eq. 1): known torques of 0-60 N·m at
  every digit, 3 s each, loading up and then down, twice; drum command against digit angle and gauge.

blocks:
  - name: cable_loading
    kind: benchtop
    posture: benchtop
    mode: ankle_torque_accuracy
    haptics: false
    trials:
      - name: loaded_cable
        trajectory:
          steps:
            values: [0, 10, 20, 30, 40, 50, 60, 50, 40, 30, 20, 10]   # N·m: up, then down (hysteresis averages out)
            seconds_each: 3
            repeats: 2
            average_last_s: 1.5
