# The simulated rig (the default when no --rig is given): the prosthesis emulator, the wrist
# exoskeleton and the participant simulated in-process (app/devices/sim/). No link, no calibration.
#   teleop rig check rigs/sim.yaml
#   teleop run protocols/demo.yaml --rig rigs/sim.yaml        (the same as --backend sim)
rig: sim
description: the simulated rig, in-process
backend: sim
arming: none

# The device's physical constants and limits (paper Sec. II; app/core/params.py says where each comes
# from). A protocol may lower a limit (device: in the protocol), never set a physical constant.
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
