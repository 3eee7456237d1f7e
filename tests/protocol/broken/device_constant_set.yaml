name: device_constant_set
description: A physical constant of the device set in a protocol (it belongs to the rig file).
device:
  capstan_ratio: 30
blocks:
  - name: walking
    kind: testing
    posture: walking
    mode: position
    trials:
      - name: passive
        trajectory: passive_walking.csv
