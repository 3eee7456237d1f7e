"""Seeded protocol fuzz (issue 12): 320 mutants of the shipped protocols, each checked in-process.

For every mutant: no exception escapes (`check_protocol` never raises), no "internal error", every
message is `FILE:LINE: ...` with a line inside the file, and no check takes over 5 s.
Timing figures: `python -m pytest tests/protocol/test_fuzz.py -q -s` prints the slowest mutant.
"""

from __future__ import annotations

import random
import re
import time
from pathlib import Path

from app.protocol.loader import check_protocol

REPO = Path(__file__).resolve().parents[2]
SHIPPED = sorted((REPO / "protocols").glob("*.yaml"))
N_MUTANTS = 320
SEED = 12
LOCATED = re.compile(r"^(?P<file>.+?):(?P<line>\d+): \S")
VALUES = ["3e1", "1e9", "-1", "0", "-0.0", "1e300", "-1e300", ".nan", ".inf", "-.inf", "NaN", "1_0", "0x1F",
          "'text'", "true", "null", "~", "[]", "{}", "[1, [2, [3]]]", "!!float abc", "!!python/object:os.system x",
          "!custom 1", "!!binary aGk=", "*nowhere", "&a 1", "2024-01-01", "'\u00e9\u4e2d'", "12:30", "'\\x00'",
          "1.0e+400", "\"\\0\"", "|\n  block", "- a", "{sine: {amplitude_deg: 1e9, frequency_hz: 1e-9}}",
          "no_such.csv", "../../etc/passwd.csv", "/dev/zero.csv", "passive_walking.csv"]
KEYS = ["name", "description", "blocks", "trials", "gains", "device", "duration_s", "mode", "posture", "kind",
        "haptics", "ilc", "x_axis", "trajectory", "alpha", "wrist_torque_max_nm", "heel_length_m", "bogus",
        "<<", "sample_rate_hz"]


def _mutate(lines: list[str], rng: random.Random) -> list[str]:
    out = list(lines)
    for _ in range(rng.randint(1, 3)):
        if not out:
            out = ["x: 1"]
        i = rng.randrange(len(out))
        row = out[i]
        kind = rng.randrange(10)
        if kind == 0 and ":" in row:  # swap a value
            key = row.split(":", 1)[0]
            out[i] = f"{key}: {rng.choice(VALUES)}"
        elif kind == 1:  # delete a line
            del out[i]
        elif kind == 2:  # duplicate a line
            out.insert(i, row)
        elif kind == 3 and ":" in row:  # rename a key
            indent = row[: len(row) - len(row.lstrip())]
            out[i] = f"{indent}{rng.choice(KEYS)}:{row.split(':', 1)[1]}"
        elif kind == 4:  # indentation
            out[i] = (" " * rng.choice((1, 2, 4))) + row if rng.random() < 0.5 else row.lstrip()
        elif kind == 5:  # junk bytes / characters
            pos = rng.randrange(len(row) + 1)
            out[i] = row[:pos] + rng.choice(["\x00", "\t", "\x7f", "\ufeff", "]", "{", "'", "\"", "&", "*", "%"]) \
                + row[pos:]
        elif kind == 6:  # a huge, negative or non-finite number
            out[i] = re.sub(r"\d+(\.\d+)?", rng.choice(["1e308", "-5", "nan", "99999999999999999999", "0"]), row,
                            count=1)
        elif kind == 7:  # an unknown key next to a real one
            indent = row[: len(row) - len(row.lstrip())]
            out.insert(i, f"{indent}{rng.choice(KEYS)}_{rng.randrange(99)}: {rng.choice(VALUES)}")
        elif kind == 8:  # deep nesting / alias expansion
            out.insert(i, rng.choice(["z: " + "[" * 200 + "]" * 200, "l0: &l0 [1, 2, 3, 4, 5, 6, 7, 8]\n"
                                      + "\n".join(f"l{k}: &l{k} [" + ", ".join([f"*l{k - 1}"] * 8) + "]"
                                                  for k in range(1, 9))]))
        else:  # truncate the file
            out = out[: i + 1]
    return out


def test_fuzzed_protocols_give_located_messages_only(tmp_path: Path) -> None:
    rng = random.Random(SEED)
    slowest = (0.0, "")
    invalid = 0
    for n in range(N_MUTANTS):
        source = rng.choice(SHIPPED)
        text = "\n".join(_mutate(source.read_text(encoding="utf-8").splitlines(), rng)) + "\n"
        path = tmp_path / f"m{n:03d}_{source.name}"
        path.write_text(text, encoding="utf-8")
        (tmp_path / "passive_walking.csv").write_text((REPO / "trajectories" / "passive_walking.csv").read_text())
        n_lines = max(1, len(text.splitlines()) + 1)
        t0 = time.perf_counter()
        messages = check_protocol(path)
        took = time.perf_counter() - t0
        slowest = max(slowest, (took, path.name))
        assert took < 5.0, (path.name, took)
        invalid += bool(messages)
        for m in messages:
            match = LOCATED.match(m)
            assert match and match["file"] == str(path), (path.name, m)
            assert 1 <= int(match["line"]) <= n_lines, (path.name, m, n_lines)
            assert "internal error" not in m, (path.name, m)
            assert "\n" not in m.strip() or "YAML" in m, (path.name, m)
    print(f"\n{N_MUTANTS} mutants, {invalid} invalid; slowest {slowest[0] * 1000:.0f} ms ({slowest[1]})")
    assert invalid > N_MUTANTS // 2
