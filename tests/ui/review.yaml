# Two walking trials long enough for the analysis' last 30 s (the GUI's numbers after each trial).
name: ui-review
description: GUI test session — two position-control walks of 34 s, then a torque-control walk of 34 s.

blocks:
  - name: walking
    kind: testing
    posture: walking
    mode: position
    haptics: false
    trials:
      - name: passive
        duration_s: 34
        trajectory: passive_walking.csv
      - name: again
        duration_s: 34
        trajectory: passive_walking.csv

  - name: torque
    kind: testing
    posture: walking
    mode: torque
    haptics: true
    trials:
      - name: more_pf
        duration_s: 34
        trajectory: more_plantarflexion.csv
