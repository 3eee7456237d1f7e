# The UDP backend talking to the target emulator on this machine (docs/hardware.md):
#   teleop rig serve --rig rigs/loopback.yaml &               (the simulated rig behind wire protocol v1)
#   teleop run protocols/demo.yaml --rig rigs/loopback.yaml
# The same file, with the lab's addresses and calibration, describes a real target.
rig: loopback
description: the target emulator (teleop rig serve) on 127.0.0.1
backend: udp
arming: required             # before each trial: sensors checked, then the drives enabled
zero: latest                 # apply the newest `teleop rig zero` file beside this one (none yet: none)

link:
  target_address: 127.0.0.1
  target_port: 47011          # the emulator's default port
  host_address: 127.0.0.1
  host_port: 0                # any free port
  sample_deadline_ms: 2.0     # wait this long for the next sensor packet, then reuse the last (stale)
  link_timeout_ms: 20         # no sensor packet for this long: the link is lost, the trial interrupted
  handshake_timeout_ms: 2000
  target_watchdog_ms: 50      # the target disables the drives when commands stop this long

# The device's physical constants and limits (paper Sec. II; the emulator simulates this device).
device:
  wrist_torque_max_nm: 1.0
  wrist_range_deg: 75.0
  capstan_ratio: 27.0
  wrist_encoder_resolution_deg: 0.18
  ankle_range_deg: 19.0
  toe_torque_max_nm: 140.0
  heel_torque_max_nm: 100.0
  heel_length_m: 0.10
  toe_length_m: 0.18
  digit_radius_m: 0.05
  motor_drum_radius_m: 0.025
  motor_velocity_max_deg_s: 2400.0
  digit_angle_min_deg: 0.0
  digit_angle_max_deg: 85.0
  sample_rate_hz: 1000.0

# Raw units ↔ SI, per channel (docs/hardware.md §8). Signs and offsets differ per digit on purpose:
# the emulator speaks raw units through the inverse of these, so every term is exercised.
calibration:
  output_range_v: 10.0
  wrist_encoder: {deg_per_count: 0.18, sign: 1, offset_deg: 0.0}       # RM08, 2000 counts/rev
  digit_encoders:
    heel: {deg_per_count: 0.18, sign: -1, offset_deg: 90.0}
    toe_lateral: {deg_per_count: 0.18, sign: 1, offset_deg: -9.0}
    toe_medial: {deg_per_count: 0.18, sign: 1, offset_deg: 0.0}
  drum_encoders:
    heel: {deg_per_count: 0.0439453125, sign: 1, offset_deg: 0.0}      # 8192 counts/rev
    toe_lateral: {deg_per_count: 0.0439453125, sign: -1, offset_deg: 0.0}
    toe_medial: {deg_per_count: 0.0439453125, sign: 1, offset_deg: 0.0}
  strain_gauges:                                                       # N·m = nm_per_v·(V − offset_v)
    heel: {nm_per_v: 25.0, offset_v: 0.012}
    toe_lateral: {nm_per_v: 17.5, offset_v: -0.031}
    toe_medial: {nm_per_v: 17.5, offset_v: 0.004}
  wrist_amplifier: {v_per_nm: 3.17, offset_v: 0.0}  # 1/27 capstan, RE-25 23.4 mN·m/A, amplifier 0.5 A/V
  drum_drives:                                      # V = v_per_deg·drum deg + offset_v
    heel: {v_per_deg: 0.05, offset_v: 0.0}
    toe_lateral: {v_per_deg: 0.05, offset_v: 0.0}
    toe_medial: {v_per_deg: 0.05, offset_v: 0.0}
  aux: {nm_per_v: 10.0, offset_v: 0.0}              # benchtop F/T sensor (emulator: the simulated one)
