"""`manifest.json` of a cohort folder: the plan (protocols, seed, participants, varied gains) and, per
participant, each session file with its status, or the failure with its seed and traceback summary.

Written atomically (a temporary file renamed over the old one) after every finished participant, so a
crash of the command loses nothing already run. The session status written here is a copy for the
reader of the folder; the resume rule reads the session files themselves (app/cohort/job.py).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

FORMAT = "teleop-cohort"
VERSION = 1
NAME = "manifest.json"


class ManifestError(ValueError):
    """The folder holds a manifest that does not fit this command (exit 2)."""


def manifest_path(out_dir: str | Path) -> Path:
    return Path(out_dir) / NAME


def read_manifest(out_dir: str | Path) -> dict[str, Any] | None:
    """The folder's manifest, or None when there is none."""
    path = manifest_path(out_dir)
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise ManifestError(f"{path}: not a readable cohort manifest ({err}); move it away or choose another --out") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ManifestError(f"{path}: not a {FORMAT} manifest; choose another --out")
    if int(data.get("version", 0)) > VERSION:
        raise ManifestError(f"{path}: manifest version {data.get('version')} is newer than this software's "
                            f"({VERSION}); update wrist-teleop")
    return data


def write_manifest(out_dir: str | Path, data: dict[str, Any]) -> Path:
    path = manifest_path(out_dir)
    tmp = path.with_name(f".{NAME}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=1, sort_keys=False) + "\n", encoding="utf-8")
    os.replace(tmp, path)
    return path


def check_same_plan(old: dict[str, Any], new: dict[str, Any], out_dir: str | Path) -> None:
    """A rerun into the same folder must be the same cohort: same protocols (their text, wherever
    they are), seed, varied gains and backend; more participants are allowed (the first ones are the
    same by construction)."""
    def same(key: str, d: dict[str, Any]) -> Any:  # noqa: ANN401
        if key != "protocols":
            return d.get(key)
        # the protocols by their text, not their path: the same cohort may be resumed from another checkout
        return [(p.get("day"), p.get("variant", 1), p.get("name"), p.get("sha256")) for p in d.get("protocols", [])]

    for key in ("cohort_seed", "vary", "protocols", "backend"):
        if same(key, old) != same(key, new):
            raise ManifestError(f"{manifest_path(out_dir)}: this folder holds another cohort ({key} differs: "
                                f"{old.get(key)!r} there, {new.get(key)!r} now); rerun with the same "
                                "arguments to resume it, or choose another --out")
