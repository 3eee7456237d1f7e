name: gains_safety_loosened
description: Safety settings loosened past what the software allows (a protocol may only tighten them).
gains:
  wrist_torque_rate_max_nm_s: 1.0e+300
  overrun_limit_s: 1.0e+300
  stale_ticks: 1000000000
blocks:
  - name: walking
    kind: testing
    posture: walking
    mode: position
    trials:
      - name: passive
        trajectory: passive_walking.csv
