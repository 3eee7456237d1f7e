"""The other end of the LSL test (tests/test_lsl.py), in its own process so that liblsl reads
LSLAPICFG before it starts: resolve a run's two streams by source id, pull until the session ends,
print what arrived as JSON."""

from __future__ import annotations

import json
import sys

import pylsl


def main(source_prefix: str) -> int:
    streams = {}
    for kind in ("telemetry", "markers"):
        found = pylsl.resolve_byprop("source_id", f"{source_prefix}-{kind}", 1, 60.0)
        if not found:
            print(json.dumps({"error": f"no {kind} stream {source_prefix}-{kind}"}))
            return 1
        streams[kind] = found[0]
    tele = pylsl.StreamInlet(streams["telemetry"], max_buflen=360)
    marks = pylsl.StreamInlet(streams["markers"], max_buflen=360)
    info = tele.info()
    ch = info.desc().child("channels").child("channel")
    labels, units = [], []
    for _ in range(info.channel_count()):
        labels.append(ch.child_value("label"))
        units.append(ch.child_value("unit"))
        ch = ch.next_sibling()
    tele.open_stream(30.0)
    marks.open_stream(30.0)
    print("connected", file=sys.stderr, flush=True)
    samples, markers = [], []
    ended = False
    while not ended:  # every pull waits at most 30 s: a run that stops sending fails the test, not hangs it
        chunk, stamps = marks.pull_chunk(timeout=0.2)
        markers += [(m[0], t) for m, t in zip(chunk, stamps, strict=True)]
        ended = any(m.startswith("session_end") for m, _ in markers)
        data, _ = tele.pull_chunk(timeout=0.0, max_samples=100000)
        samples += data
    while True:  # what was pushed before the session_end marker, still in transit
        data, _ = tele.pull_chunk(timeout=2.0, max_samples=100000)
        if not data:
            break
        samples += data
    tele.close_stream()
    marks.close_stream()
    print(json.dumps({"labels": labels, "units": units, "samples": samples, "markers": markers,
                      "rate": info.nominal_srate(), "type": info.type()}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1]))
