"""DDS stays on loopback: a running node's sockets."""

from __future__ import annotations

import re
from pathlib import Path

from conftest import PYTHON
from stack_helpers import poll_until, shm_health_check_ms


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


def _shm_ports(pid: int) -> set[Path]:
    """The Fast DDS shared-memory port segments (`/dev/shm/fastdds_port<id>`) mapped by pid."""
    out = set()
    for line in Path(f"/proc/{pid}/maps").read_text().splitlines():
        cols = line.split(maxsplit=5)
        if len(cols) == 6 and re.fullmatch(r"/dev/shm/fastdds_port\d+", cols[5]):
            out.add(Path(cols[5]))
    return out


def test_the_recorder_port_has_a_30_s_health_check_and_the_other_nodes_keep_1_s(launch, tmp_path):
    """walker_ros.ros.transport: a recorder stopped for seconds was cut off from the simulator
    by shared memory's port regeneration after 1 s; its process takes the recorder profile.

    A port segment keeps the health check of the process that created it: one that a live
    process still maps (a writer keeps every port it pushed into open, as this session's graph
    node does for the nodes of earlier tests) is reopened as it is by the next participant of
    that port id. The pair therefore walks in a domain nobody holds (docs/reliability.md)."""
    from ament_index_python.packages import get_package_prefix

    from walker_ros.cli.run_domain import claim_free_domain

    env = {"ROS_DOMAIN_ID": str(claim_free_domain(probe=True))}
    exe = f"{get_package_prefix('walker_ros')}/lib/walker_ros/recorder_node"
    pub = launch("publisher", [PYTHON, "-m", "helpers.publish_all"], env=env)
    rec = launch("recorder", [exe, "--ros-args", "-p", f"bag_path:={tmp_path / 'bag'}"], env=env)
    poll_until(
        lambda: "ready" in rec.output() and _shm_ports(rec.pid) and _shm_ports(pub.pid),
        60,
        "the recorder ready and both shared-memory ports mapped",
        [rec.proc, pub.proc],
        lambda: rec.output() + pub.output(),
        0.1,
    )
    assert "(shared-memory health check 30 s)" in rec.output()
    mine, theirs = _shm_ports(rec.pid), _shm_ports(pub.pid)
    checks = {p: shm_health_check_ms(p) for p in mine}
    assert any(v == {30000} for v in checks.values()), checks
    # the publisher's own ports (the ones the recorder does not map): Fast DDS's default
    assert all(shm_health_check_ms(p) == {1000} for p in theirs - mine), theirs - mine
    # and the recorder's profile keeps DDS on loopback as the shipped one does
    addrs = _udp_sockets(rec.pid)
    unicast = [a for a in addrs if not 224 <= int(a[6:8], 16) <= 239]
    assert unicast and all(a == "0100007F" for a in unicast), addrs
