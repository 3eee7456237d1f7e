# A one-trial session whose protocol asks for session fields (the start dialog's "Session information").
name: ui-session-info
description: GUI test session — one seated sine, with the session fields a lab asks for at the start.

session_info:
  experimenter: {type: str, required: true, help: who runs the session}
  session_number: {type: int, required: true}
  amputation_side: {type: choice, choices: [left, right], required: true}
  notes: {type: str, default: none}

blocks:
  - name: seated
    kind: training
    posture: seated
    mode: position
    trials:
      - name: sine
        duration_s: 2
        trajectory: {sine: {amplitude_deg: 10, frequency_hz: 0.5, window_s: 1}}
