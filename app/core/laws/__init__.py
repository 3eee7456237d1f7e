"""The control laws, one object each: position control (`position`, paper Eq. 1-2), torque control
(`torque`, Eq. 3-5) and the benchtop tests (`benchtop`, Sec. IV). `base` holds what they share: the
tick's input (`LawInput`), the result (`Demand`) and the interface (`ControlLaw`).

The controller (app/core/controller.py) picks one by mode and keeps everything around it: the state
machine, the soft ramps, the watchdog and the safety limits."""
