# yaml-language-server: $schema=protocol.schema.json
# Day 2 of the walking experiment of Welker et al., Sec. V-A and Fig. 6: POSITION control,
# first without haptic feedback, then the same blocks again with it.
#
# Position control (Sec. III-A): the ankle follows the wrist, theta_ankle_des = alpha*theta_wrist,
# with cable compensation and iterative learning (Eq. 1); with haptics on, the wrist feels the
# ankle torque, tau_wrist = k_t*tau_ankle (Eq. 2).
# Iterative learning runs only in the last 90 s of the walking trials (Sec. V-A: 3.5 minutes to
# settle into a consistent cyclic pattern first), so it turns on at 210 s of each 5-minute trial.
# Walking trajectories are drawn against percent gait cycle and restart at every heel strike.
# Every block has two 5-minute trials with two different trajectories (Fig. 6); training is seated
# or standing with sines against time, never walking, and its trajectories differ from the testing
# ones (Sec. V-B). docs/paper_fig6.yaml is the paper's protocol as data.
# Check it with: teleop validate protocols/day2_position_control.yaml

name: day2_position_control
description: >
  Day 2 (Welker et al., Fig. 6): position control without haptic feedback (training seated and
  standing with sines, testing while walking with passive walking and active push-off), then the
  same three blocks with haptic feedback of ankle torque at the wrist. Iterative learning for the
  last 90 s of every walking trial. Two 5-minute trials per block.

# k_c of Eq. 1 IDENTIFIED on the benchtop, not copied from the simulator: the loaded-cable test
# (protocols/benchtop_cable_loading.yaml, `teleop analyze` -> "k_c estimate"), mean over seeds 1-3 of
# the simulated rig (seeds 1, 2, 3: 0.1453, 0.1473, 0.1503; mean 0.1476) -> 0.148 drum °/N·m. Re-identify on the real rig.
gains:
  k_c_deg_per_nm: 0.148

defaults:
  mode: position
  duration_s: 300      # 5 minutes per trial (Sec. V-A)

blocks:
  # ---- without haptic feedback (Pos) --------------------------------------------------------
  # Training seated and standing: sines against time, the display restarts every window_s.
  - name: pos_training_seated
    kind: training
    posture: seated
    haptics: false
    trials:
      - name: small_slow_sine
        trajectory: {sine: {amplitude_deg: 10, frequency_hz: 0.2, window_s: 10}}
      - name: large_fast_sine
        trajectory: {sine: {amplitude_deg: 25, frequency_hz: 0.5, window_s: 10}}

  - name: pos_training_standing
    kind: training
    posture: standing
    haptics: false
    trials:
      - name: medium_sine
        trajectory: {sine: {amplitude_deg: 15, frequency_hz: 0.3, window_s: 10}}
      - name: large_sine
        trajectory: {sine: {amplitude_deg: 25, frequency_hz: 0.4, window_s: 10}}

  # Testing (Fig. 7 and 8, "Pos").
  - name: pos_testing_walking
    kind: testing
    posture: walking
    haptics: false
    x_axis: gait
    ilc: {last_s: 90}
    trials:
      - name: passive_walking
        trajectory: passive_walking.csv
      - name: active_push_off
        trajectory: active_push_off.csv

  # ---- with haptic feedback (PosH): the same blocks, the wrist now feels the ankle torque -----
  - name: posh_training_seated
    kind: training
    posture: seated
    haptics: true
    trials:
      - name: small_slow_sine
        trajectory: {sine: {amplitude_deg: 10, frequency_hz: 0.2, window_s: 10}}
      - name: large_fast_sine
        trajectory: {sine: {amplitude_deg: 25, frequency_hz: 0.5, window_s: 10}}

  - name: posh_training_standing
    kind: training
    posture: standing
    haptics: true
    trials:
      - name: medium_sine
        trajectory: {sine: {amplitude_deg: 15, frequency_hz: 0.3, window_s: 10}}
      - name: large_sine
        trajectory: {sine: {amplitude_deg: 25, frequency_hz: 0.4, window_s: 10}}

  # Testing (Fig. 7 and 8, "PosH").
  - name: posh_testing_walking
    kind: testing
    posture: walking
    haptics: true
    x_axis: gait
    ilc: {last_s: 90}
    trials:
      - name: passive_walking
        trajectory: passive_walking.csv
      - name: active_push_off
        trajectory: active_push_off.csv
