# yaml-language-server: $schema=protocol.schema.json
# Benchtop: ankle prosthesis position response (paper Sec. IV-B, Fig. 5): the prosthesis held in
# mid-air so every digit moves freely; the position chain of Eq. 1 (ankle angle -> digit angles with
# the fit's height and toe offset -> motor drums, cable compensation k_c), no iterative learning, a
# sine of ankle angle at 0.25, 0.5, ..., 10 Hz, 3 s each. Amplitude in degrees of ankle angle.
#   teleop run protocols/benchtop_ankle_position.yaml --backend sim --out runs/

name: benchtop_ankle_position
description: >
  Ankle prosthesis position frequency response in mid-air: ankle angle sines of 5 deg at 0.25-10 Hz in
  0.25 Hz steps, 3 s each (paper Sec. IV-B, Fig. 5).

blocks:
  - name: ankle_position_response
    kind: benchtop
    posture: benchtop
    mode: ankle_position_response
    haptics: false
    trials:
      - name: sweep_0_25_10_hz
        trajectory:
          sweep:
            frequencies_hz: {start: 0.25, stop: 10, step: 0.25}
            amplitude: 5        # deg of ankle angle
            seconds_each: 3
