# yaml-language-server: $schema=protocol.schema.json
# Day 1 of the walking experiment of Welker et al., Sec. V-A and Fig. 6:
# the participant acclimates to the system, then practises and is tested on TORQUE control.
#
# Torque control (Sec. III-B): the ankle follows a baseline spring, and the wrist adds torque on top,
# tau_ankle_des = k_s*theta_ankle + k_a*theta_wrist (Eq. 3); with haptics on, the wrist feels a
# virtual spring, tau_wrist = -k_w*theta_wrist (Eq. 5). The participant acts in stance only, so the
# walking trajectories are drawn against percent stance.
# Every training and testing block has two 5-minute trials with two different trajectories (Fig. 6);
# training is seated or standing with sines against time, never walking, and its trajectories differ
# from the testing ones (Sec. V-B). docs/paper_fig6.yaml is the paper's protocol as data.
# Check it with: teleop validate protocols/day1_torque_control.yaml

name: day1_torque_control
description: >
  Day 1 (Welker et al., Fig. 6): acclimation (an addition: the paper does not say what it was), then
  torque control with the wrist virtual spring: training seated and standing with sines, and testing
  while walking with less and more plantarflexion torque at push-off. Two 5-minute trials per
  training or testing block.

# k_c of Eq. 1 IDENTIFIED on the benchtop, not copied from the simulator: the loaded-cable test
# (protocols/benchtop_cable_loading.yaml, `teleop analyze` -> "k_c estimate"), mean over seeds 1-3 of
# the simulated rig (seeds 1, 2, 3: 0.1453, 0.1473, 0.1503; mean 0.1476) -> 0.148 drum °/N·m. Re-identify on the real rig.
gains:
  k_c_deg_per_nm: 0.148

defaults:
  mode: torque
  haptics: true        # torque mode: the wrist virtual spring of Eq. 5
  duration_s: 300      # 5 minutes per trial (Sec. V-A)

blocks:
  # ADDITION (not in the paper; listed in docs/paper_fig6.yaml under additions): the paper says only
  # that the participant "acclimated to the system" on day 1. This reading of it is ours, and its
  # 120 s trials are shorter than the 5 minutes of the paper's training and testing trials.
  # Acclimation: two short, slow sines in position control without haptics, seated, so the
  # participant learns the display and what the ankle does when the wrist moves.
  - name: acclimation
    kind: training
    posture: seated
    mode: position
    haptics: false
    duration_s: 120
    trials:
      - name: slow_sine
        trajectory: {sine: {amplitude_deg: 10, frequency_hz: 0.1, window_s: 20}}
      - name: medium_sine
        trajectory: {sine: {amplitude_deg: 15, frequency_hz: 0.25, window_s: 10}}

  # Torque-control training, seated: sines of various amplitudes and frequencies against time;
  # the display restarts every window_s seconds (Sec. V-B).
  - name: torque_training_seated
    kind: training
    posture: seated
    trials:
      - name: small_slow_sine
        trajectory: {sine: {amplitude_deg: 10, frequency_hz: 0.2, window_s: 10}}
      - name: large_fast_sine
        trajectory: {sine: {amplitude_deg: 20, frequency_hz: 0.4, window_s: 10}}

  # Torque-control training, standing: the same idea, other sines.
  - name: torque_training_standing
    kind: training
    posture: standing
    trials:
      - name: medium_sine
        trajectory: {sine: {amplitude_deg: 15, frequency_hz: 0.3, window_s: 10}}
      - name: large_sine
        trajectory: {sine: {amplitude_deg: 20, frequency_hz: 0.5, window_s: 10}}

  # Testing: the paper's torque-control results (Fig. 7, Fig. 9) come from these two trials.
  - name: torque_testing_walking
    kind: testing
    posture: walking
    x_axis: stance
    trials:
      - name: less_plantarflexion
        trajectory: less_plantarflexion.csv
      - name: more_plantarflexion
        trajectory: more_plantarflexion.csv
