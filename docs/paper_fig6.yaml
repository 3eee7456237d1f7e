# The walking experiment's protocol as the paper states it (Welker et al., Sec. V-A, V-B, Fig. 6 and
# its caption), as data. tests/dryrun/test_paper_fig6.py checks that the shipped day-1 and day-2
# protocols (protocols/day1_torque_control.yaml, protocols/day2_position_control.yaml) agree with it.
# Every block the shipped protocols add beyond the paper is listed under `additions`, and is marked
# "ADDITION" in a comment above the block in its protocol file.
#
# Quotes (Sec. V-A unless noted):
#   "On the first day of the experiment, the participant acclimated to the system, then we tested
#    torque control. The position controller was tested on the second day."
#   "For each type of control, the participant completed multiple training trials to practice
#    teleoperating the ankle while seated or standing before walking."
#   "for the position control condition, he first completed training and testing trials without haptic
#    feedback before haptic feedback was added"
#   "During each training or testing block, the participant completed two trials of five minutes each,
#    following two separate wrist trajectories"
#   "Iterative learning was turned on only in the last 90 seconds of the position control walking trials."
#   Sec. V-B: "The desired wrist trajectories given for the training conditions were different from the
#    test conditions ... In all training trials where the subject was seated or standing, the desired
#    trajectories were sine waves of various amplitudes and frequencies. The horizontal axis of the
#    displayed graph was based on time ... The horizontal axis used for position control was percent
#    gait cycle ... For torque control ... percent stance was used as the horizontal axis"
#   Fig. 6 caption: "All trials lasted 5 minutes, and two different trajectories were provided for
#    each training or testing condition."

trial_duration_s: 300
trials_per_block: 2
ilc_last_s: 90            # position-control walking trials only

days:
  - day: 1
    protocol: day1_torque_control
    acclimation_before: true    # stated, but not what it consisted of: see additions
    conditions:               # in the order they were run
      - name: torque
        mode: torque
        haptics: true         # the wrist virtual spring of Eq. 5 is part of torque control
        blocks:
          - {kind: training, postures: [seated, standing], trajectory: sine, x_axis: time, ilc: false}
          - kind: testing
            postures: [walking]
            trajectory: table
            x_axis: stance
            ilc: false
            trials: [less_plantarflexion, more_plantarflexion]
  - day: 2
    protocol: day2_position_control
    acclimation_before: false
    conditions:
      - name: pos
        mode: position
        haptics: false
        blocks:
          - {kind: training, postures: [seated, standing], trajectory: sine, x_axis: time, ilc: false}
          - kind: testing
            postures: [walking]
            trajectory: table
            x_axis: gait
            ilc: true
            trials: [passive_walking, active_push_off]
      - name: posh
        mode: position
        haptics: true
        blocks:
          - {kind: training, postures: [seated, standing], trajectory: sine, x_axis: time, ilc: false}
          - kind: testing
            postures: [walking]
            trajectory: table
            x_axis: gait
            ilc: true
            trials: [passive_walking, active_push_off]

additions:
  - protocol: day1_torque_control
    block: acclimation
    what: two seated position-control sine trials of 120 s without haptics, before torque training
    why: >
      The paper says the participant "acclimated to the system" on day 1 but not how; these trials are
      this software's reading of it. They are shorter than the paper's 5 minutes ("All trials lasted 5
      minutes" refers to the training and testing trials of Fig. 6) and are not training or testing of a
      control scheme.
