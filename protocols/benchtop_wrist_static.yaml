# yaml-language-server: $schema=protocol.schema.json
# Benchtop: wrist exoskeleton static torque accuracy (paper Sec. IV-C): the virtual spring of Eq. 5
# about the neutral angle, five known masses hung from the wrist base in turn, the whole series three
# times, first with the device upright (the exoskeleton holds the mass with extension torque), then
# upside down (flexion). Each mass is held 6 s; the commanded torque and the known, angle-compensated
# torque of the mass (m·g·r·cos θ) are averaged over the last 2 s (steady state).
# Values are masses in kg; with the default k_w = 0.02 N·m/° the heaviest (0.785 N·m at the rig's
# 8 cm lever) settles ~34° from neutral.
#   teleop run protocols/benchtop_wrist_static.yaml --backend sim --out runs/

name: benchtop_wrist_static
description: >
  Wrist exoskeleton static torque accuracy: virtual spring against five hanging masses, in
  triplicate, in extension and in flexion (device upside down), steady-state averages (paper Sec. IV-C).

blocks:
  - name: wrist_static_torque
    kind: benchtop
    posture: benchtop
    mode: wrist_static_torque
    haptics: false
    trials:
      - name: five_masses
        trajectory:
          steps:
            values: [0.2, 0.4, 0.6, 0.8, 1.0]   # kg
            seconds_each: 6
            repeats: 3
            directions: [extension, flexion]
            average_last_s: 2
