"""The local cluster listens on the loopback interface only, on ephemeral ports: every listening TCP
socket of this process, the nannies and the workers, read from /proc (what `ss -tanp` shows)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

from app.cohort.cluster import cohort_client

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
LISTEN = "0A"


def _socket_inodes(pid: int) -> set[str]:
    found = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            found.add(target[8:-1])
    return found


def _children(pid: int) -> set[int]:
    kids = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text().split()
        kids.update(int(k) for k in text)
    return kids


def _listening() -> dict[str, tuple[str, int]]:
    """inode → (address hex, port) of every listening TCP socket on the machine."""
    out = {}
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            cols = line.split()
            addr, port = cols[1].split(":")
            if cols[3] == LISTEN:
                out[cols[9]] = (addr, int(port, 16))
    return out


def test_the_local_cluster_listens_on_127_0_0_1_only_on_ephemeral_ports() -> None:
    with cohort_client(workers=2) as client:
        workers = set(client.run(os.getpid).values())
        pids = {os.getpid(), *_children(os.getpid()), *workers}
        inodes = set().union(*(_socket_inodes(p) for p in pids))
        ours = {i: a for i, a in _listening().items() if i in inodes}
    assert len(workers) == 2
    assert len(ours) >= 3  # the scheduler and two workers at least
    lo, hi = (int(x) for x in Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split())
    for addr, port in ours.values():
        assert addr == "0100007F", f"a socket listens on {addr}, not 127.0.0.1"
        assert lo <= port <= hi, f"port {port} is not ephemeral ({lo}-{hi})"
