name: device_invalid
description: A torque limit of zero.
device:
  wrist_torque_max_nm: 0
blocks:
  - name: walking
    kind: testing
    posture: walking
    mode: position
    trials:
      - name: passive
        trajectory: passive_walking.csv
