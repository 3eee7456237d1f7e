# yaml-language-server: $schema=protocol.schema.json
# Benchtop: ankle torque measurement accuracy (paper Sec. IV-A): known torques of 0 to 15 N·m applied
# at the digits (the largest torque the paper applied) while the prosthesis holds its neutral pose;
# the strain gauges' readings are compared with the known torque over the last 1.5 s of each 3 s step,
# three times through the series. Values in N·m of digit torque.
#   teleop run protocols/benchtop_ankle_torque_accuracy.yaml --backend sim --out runs/

name: benchtop_ankle_torque_accuracy
description: >
  Ankle torque measurement accuracy: known torques of 0-15 N·m at every digit, 3 s each, three
  times, strain gauges against the known torque (paper Sec. IV-A).

blocks:
  - name: ankle_torque_accuracy
    kind: benchtop
    posture: benchtop
    mode: ankle_torque_accuracy
    haptics: false
    trials:
      - name: known_torques
        trajectory:
          steps:
            values: [0, 3, 6, 9, 12, 15]   # N·m
            seconds_each: 3
            repeats: 3
            average_last_s: 1.5
