# A block with a checklist (ticked before its first trial), then one without.
name: ui-checklist
description: GUI test session — checklist before the first block.

blocks:
  - name: seated
    kind: training
    posture: seated
    mode: position
    haptics: false
    checklist: [tare the gauges, check the cuff]
    trials:
      - name: one
        duration_s: 1
        trajectory: {sine: {amplitude_deg: 10, frequency_hz: 0.5, window_s: 2}}
      - name: two
        duration_s: 1
        trajectory: {sine: {amplitude_deg: 10, frequency_hz: 0.5, window_s: 2}}
