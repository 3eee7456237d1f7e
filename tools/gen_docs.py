"""Rewrite the generated parts of the documentation from the code that defines them.

    python tools/gen_docs.py [--check]

- docs/recording_format.md: the dataset table between `<!-- columns:begin -->` and
  `<!-- columns:end -->`, from `app.recording.schema.markdown_table()`.
- docs/protocols.md: the gains and device tables between `<!-- gains:begin -->`/`<!-- gains:end -->`
  and `<!-- device:begin -->`/`<!-- device:end -->`, from `app.protocol.reference_md`.
- docs/protocol_reference.md: the whole file, from `app.protocol.reference_md.reference()`.
`--check` changes nothing and exits 1 if a file is not current (the tests run the same check).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

BEGIN, END = "<!-- columns:begin -->", "<!-- columns:end -->"


def render_recording_format(text: str) -> str:
    from app.recording.schema import markdown_table

    head, sep, rest = text.partition(BEGIN)
    if not sep or END not in rest:
        raise SystemExit(f"docs/recording_format.md: markers {BEGIN} … {END} not found")
    _, _, tail = rest.partition(END)
    return f"{head}{BEGIN}\n{markdown_table()}{END}{tail}"


def _between(text: str, name: str, body: str, where: str) -> str:
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    head, sep, rest = text.partition(begin)
    if not sep or end not in rest:
        raise SystemExit(f"{where}: markers {begin} … {end} not found")
    _, _, tail = rest.partition(end)
    return f"{head}{begin}\n{body}{end}{tail}"


def render_protocols(text: str) -> str:
    from app.protocol.reference_md import device_table, gains_table

    text = _between(text, "gains", gains_table(), "docs/protocols.md")
    return _between(text, "device", device_table(), "docs/protocols.md")


def render_reference(_: str) -> str:
    from app.protocol.reference_md import reference

    return reference()


GENERATED = {ROOT / "docs" / "recording_format.md": render_recording_format,
             ROOT / "docs" / "protocols.md": render_protocols,
             ROOT / "docs" / "protocol_reference.md": render_reference}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only report files that are not current (exit 1)")
    args = ap.parse_args(argv)
    stale = []
    for path, render in GENERATED.items():
        old = path.read_text(encoding="utf-8") if path.exists() else ""
        new = render(old)
        if new != old:
            stale.append(path)
            if not args.check:
                path.write_text(new, encoding="utf-8")
    for path in stale:
        print(f"{path.relative_to(ROOT)}: {'not current' if args.check else 'rewritten'}")
    return 1 if stale and args.check else 0


if __name__ == "__main__":
    raise SystemExit(main())
