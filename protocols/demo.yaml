# yaml-language-server: $schema=protocol.schema.json
# A 2-minute tour for newcomers: one of each kind of trial, on the simulated rig or the real one.
#   teleop validate protocols/demo.yaml
#   teleop run protocols/demo.yaml --backend sim --out runs/
#
# 1. 30 s seated, position control, following a sine against time (no haptics).
# 2. 60 s walking, position control with haptic feedback, passive walking against percent gait;
#    iterative learning switches on for the last 20 s (at 40 s).
# 3. 30 s walking, torque control with the wrist virtual spring, more plantarflexion at push-off,
#    against percent stance.

name: demo
description: >
  Two-minute demo: a 30 s seated sine in position control, a 60 s position-control walking trial
  with haptics and iterative learning for the last 20 s, and a 30 s torque-control walking trial.

blocks:
  - name: seated_sine
    kind: training
    posture: seated
    mode: position
    haptics: false
    trials:
      - name: sine
        duration_s: 30
        trajectory: {sine: {amplitude_deg: 15, frequency_hz: 0.25, window_s: 8}}

  - name: position_walking
    kind: testing
    posture: walking
    mode: position
    haptics: true      # Eq. 2: the wrist feels the ankle torque
    ilc: {last_s: 20}
    trials:
      - name: passive_walking
        duration_s: 60
        trajectory: passive_walking.csv

  - name: torque_walking
    kind: testing
    posture: walking
    mode: torque
    haptics: true      # Eq. 5: the wrist virtual spring
    trials:
      - name: more_plantarflexion
        duration_s: 30
        trajectory: more_plantarflexion.csv
