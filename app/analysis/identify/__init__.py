"""`teleop identify`: the simulated rig's physical parameters estimated from a rig's benchtop session files.

The simulated rig (app/devices/sim/) is a grey-box model; these modules fit the parameters its
benchtop tests can see to what a rig's benchtop recordings show, so that a simulated rig can be the
identified twin of a real one (`teleop identify FILES... --out rigs/NAME.yaml`, then `--rig`):

- steps.py: per steady step of a steps test, the means of what it recorded;
- gauges.py: the strain gauges' hysteresis, gains and noise (known torques against the readings);
- cable.py: the drive's static compliance and the Bowden cable's stiffness, bedding stretch,
  conduit friction and slack (drum and digit encoders under known loads);
- servo.py: the drum servo's natural frequency (drum encoder against its command, mid-air sweep);
- result.py: the estimates with their standard errors, the table and the rig file written from them.

The command is app/runtime/identify_command.py (it also reads the simulated rig's own assumptions).
"""
