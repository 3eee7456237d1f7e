"""Checks on the paths a `teleop` command is given, before any work starts: each bad one is a single
line on stderr and exit 2 (never a traceback, never a hang on a FIFO or a device)."""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path


def out_dir_problem(option: str, value: str) -> str | None:
    """Why `value` cannot be the output folder (creating it if needed), or None."""
    p = Path(value)
    if p.exists() and not p.is_dir():
        return f"{option} {value}: is a file, not a folder; give a folder for the outputs"
    ancestor = p
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if ancestor.exists() and not ancestor.is_dir():
        return f"{option} {value}: {ancestor} is a file, so there can be no folder under it; give another folder"
    try:
        p.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=p):
            pass
    except OSError as exc:
        return f"{option} {value}: cannot write there ({exc.strerror or exc}); give a folder you can write to"
    return None


def input_file_problem(option: str, value: str, what: str) -> str | None:
    """Why `value` cannot be read as an input file (missing, a folder, a FIFO, a device), or None."""
    try:
        mode = os.stat(value).st_mode
    except OSError as exc:
        return f"{option}{value}: {exc.strerror or exc}; give {what}"
    if stat.S_ISDIR(mode):
        return f"{option}{value}: is a folder; give {what}"
    if not stat.S_ISREG(mode):
        return f"{option}{value}: is not a regular file (a FIFO or a device); give {what}"
    return None
