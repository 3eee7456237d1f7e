"""The hardware link: wire protocol v1 (`wire.py`), the host side (`backend.py`: UdpBackend) and the
target emulator (`emulator.py`: `teleop rig serve`). docs/hardware.md is the specification."""
