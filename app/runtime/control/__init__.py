"""The control process: its command API, the client the GUI uses, the process, the telemetry ring,
the real-time helpers, and the in-process link (same API, one process) for tests and slow machines."""
