# yaml-language-server: $schema=protocol.schema.json
# Benchtop: wrist exoskeleton open-loop torque response (paper Sec. IV-C, Fig. 5): a copy of the
# exoskeleton with a 6-axis force/torque sensor (ATI Nano17) in the joint opposite the capstan drive,
# its main frame grounded; the commanded wrist torque is a sine at 0.25, 0.5, ..., 10 Hz, 3 s each,
# the output the sensor's torque. Amplitude in N·m; 0.5 N·m at 10 Hz changes at 31 N·m/s, within the
# 40 N·m/s rate limit of the safety layer.
#   teleop run protocols/benchtop_wrist_torque.yaml --backend sim --out runs/

name: benchtop_wrist_torque
description: >
  Wrist exoskeleton open-loop torque frequency response on a force/torque sensor: torque sines of
  0.5 N·m at 0.25-10 Hz in 0.25 Hz steps, 3 s each (paper Sec. IV-C, Fig. 5).

blocks:
  - name: wrist_torque_response
    kind: benchtop
    posture: benchtop
    mode: wrist_torque_response
    haptics: false
    trials:
      - name: sweep_0_25_10_hz
        trajectory:
          sweep:
            frequencies_hz: {start: 0.25, stop: 10, step: 0.25}
            amplitude: 0.5      # N·m of wrist torque
            seconds_each: 3
