"""DDS stays on loopback: a running node's sockets."""

from __future__ import annotations

import re
from pathlib import Path

from conftest import PYTHON


def _socket_inodes(pid: int) -> set[str]:
    out = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = fd.readlink().as_posix()
        except OSError:
            continue
        m = re.fullmatch(r"socket:\[(\d+)\]", target)
        if m:
            out.add(m.group(1))
    return out


def _udp_sockets(pid: int) -> list[str]:
    inodes = _socket_inodes(pid)
    addrs = []
    for table in ("udp", "udp6"):
        lines = Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]
        for line in lines:
            cols = line.split()
            if cols[9] in inodes:
                addrs.append(cols[1].split(":")[0])
    return addrs


def _igmp_groups() -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    device = ""
    for line in Path("/proc/net/igmp").read_text().splitlines()[1:]:
        if not line.startswith("\t"):
            device = line.split()[1]
            out.setdefault(device, set())
        else:
            out[device].add(line.split()[0])
    return out


def test_dds_sockets_of_a_running_node_are_bound_to_loopback(launch, ros_graph):
    pub = launch("publisher", [PYTHON, "-m", "helpers.publish_all"])
    ros_graph.wait_for_node("walker_test_publisher", 60)
    addrs = _udp_sockets(pub.pid)
    assert addrs, "the node has no UDP sockets"
    # /proc/net/udp shows addresses as little-endian hex: 0100007F is 127.0.0.1. Discovery's
    # multicast receive socket is bound to its group (239.255.0.1, 0100FFEF); the group must be
    # joined on the loopback interface only.
    unicast = [a for a in addrs if not 224 <= int(a[6:8], 16) <= 239]
    groups = {a for a in addrs if a not in unicast}
    assert unicast and all(a == "0100007F" for a in unicast), addrs
    for device, joined in _igmp_groups().items():
        if device != "lo":
            assert not groups & joined, f"{device} joined {groups & joined}"
