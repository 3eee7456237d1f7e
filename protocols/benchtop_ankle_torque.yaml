# yaml-language-server: $schema=protocol.schema.json
# Benchtop: ankle prosthesis torque response (paper Sec. IV-A, Fig. 5): every digit's tip clamped in a
# rigid frame, Eq. 4 torque control (velocity of the motor drum from the digit's torque error), a sine
# of digit torque at 1, 2, ..., 10 Hz, 3 s each. All three digits get the same reference at once;
# clamped, they do not interact (the paper tested them one at a time and found them identical).
# The torque stays between 5 and 15 N·m (offset ± amplitude, N·m): a Bowden cable can only pull, and
# 15 N·m is the largest torque the paper applied on the bench. Iterative learning off (paper).
# k_p: the walking gain (50 °/s per N·m, for the soft foot-ground contact of ~3 N·m/°) would ring in
# the frame, where the load is ~5× stiffer (cable 17.5 N·m/° in series with the clamped digit's
# ~75 N·m/°). As a lab re-tunes it for the fixture: 14 °/s per N·m gave [37]'s 19 ms rise on the rig
# without drive yield and cable bedding; on the rig with them (app/devices/sim/params.py) 14 lags 67°
# at 10 Hz, so k_p was re-tuned here, on this benchtop test alone, to the lowest gain that meets the
# paper's Sec. IV targets: 22 (seeds 1, 2: lag ≤ 45.7°, magnitude 0.22 … 0.98 dB; 23 peaked at +1.02 dB).

name: benchtop_ankle_torque
description: >
  Ankle prosthesis torque frequency response in a rigid frame: digit torque sines of 5 N·m about
  10 N·m at 1-10 Hz in 1 Hz steps, 3 s each (paper Sec. IV-A, Fig. 5).

blocks:
  - name: ankle_torque_response
    kind: benchtop
    posture: benchtop
    mode: ankle_torque_response
    haptics: false
    gains: {k_p_deg_s_per_nm: 22}
    trials:
      - name: sweep_1_10_hz
        trajectory:
          sweep:
            frequencies_hz: {start: 1, stop: 10, step: 1}
            amplitude: 5        # N·m of digit torque
            offset: 10          # N·m
            seconds_each: 3
