"""walker_ros.ros.shm_ports: a starting node does not take the shared-memory port of a killed
participant that a live process still maps (the restarted node that heard nobody's node names)."""

from __future__ import annotations

import fcntl
import os
import re
import signal
import time
from pathlib import Path

from conftest import PYTHON
from stack_helpers import poll_until, shm_health_check_ms

from walker_ros.ros import shm_ports

DOMAIN = 7  # ports 9160-9399 in the fake directories


def _fake(
    tmp_path: Path, maps: dict[int, list[str]], locks: list[int], segments: list[int] = ()
) -> tuple[Path, Path]:
    """A /proc with one ``maps`` file per pid (lines naming segments) and a /dev/shm with a
    segment for every port named there, in ``locks`` or in ``segments``, and a lock file per
    port in ``locks``."""
    proc, shm = tmp_path / "proc", tmp_path / "shm"
    shm.mkdir()
    named = {int(p) for lines in maps.values() for x in lines for p in re.findall(r"port(\d+)", x)}
    for port in named | set(locks) | set(segments):
        (shm / f"fastdds_port{port}").write_bytes(b"\0" * 64)
    (proc / "self").mkdir(parents=True)  # not a pid: skipped
    for pid, lines in maps.items():
        (proc / str(pid)).mkdir()
        (proc / str(pid) / "maps").write_text(
            "".join(f"7f00-7f10 rw-s 00000000 00:1a 42 {line}\n" for line in lines)
            + "7f20-7f30 r-xp 00000000 08:01 7 /usr/lib/libc.so.6\n"
        )
    for port in locks:
        (shm / f"fastdds_port{port}_el").touch()
    return proc, shm


def test_ports_fast_dds_would_not_make_anew_are_claimed(tmp_path):
    """Claimed: a port a live process maps while no listener holds its lock, and a segment without
    a lock file (taken over as it is); not: a live listener's, this process's own, a dead
    listener's that nobody maps (Fast DDS makes it anew), other domains', multicast ports."""
    data = 9161  # a data port of the domain (7411 + 250 * 7)
    live = 9163  # a port whose listener lives
    mine = 9165  # mapped by this process only
    flow = 7004  # a graph reader's port (the machine-wide range)
    removed = 7005  # mapped only as "(deleted)": its name is another segment's now
    other_domain = 9411  # domain 8's
    multicast = 9150  # no lock file: a shared port
    orphan = 9167  # a segment without a lock file, mapped by nobody: reused as it is
    zombie = 9169  # a dead listener's, mapped by nobody: Fast DDS makes it anew
    proc, shm = _fake(
        tmp_path,
        {
            100: [f"/dev/shm/fastdds_port{p}" for p in (data, live, flow, other_domain, multicast)]
            + [f"/dev/shm/fastdds_port{removed} (deleted)"],
            200: [f"/dev/shm/fastdds_port{data}", "/dev/shm/fastdds_3f2a9c"],
            300: [f"/dev/shm/fastdds_port{mine}"],
        },
        [data, live, mine, flow, removed, other_domain, zombie],
        [orphan],
    )
    assert shm_ports.mapped_ports(proc, skip_pid=300) == {
        data: {100, 200}, live: {100}, flow: {100}, other_domain: {100}, multicast: {100}
    }  # fmt: skip
    listener = os.open(shm / f"fastdds_port{live}_el", os.O_RDONLY)
    fcntl.flock(listener, fcntl.LOCK_EX | fcntl.LOCK_NB)  # a live listener holds its lock
    try:
        with shm_ports.claim_stale_ports(DOMAIN, shm=shm, proc=proc, pid=300) as claim:
            assert claim.ports == [flow, data, orphan]
            assert (shm / f"fastdds_port{orphan}_el").exists()  # made, as Fast DDS makes it
            for port in claim.ports:  # held: Fast DDS's own try at the lock fails
                fd = os.open(shm / f"fastdds_port{port}_el", os.O_RDONLY)
                try:
                    try:
                        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                        raise AssertionError(f"port {port}'s lock was not held")
                    except BlockingIOError:
                        pass
                finally:
                    os.close(fd)
        for port in (flow, data, orphan):  # let go
            fd = os.open(shm / f"fastdds_port{port}_el", os.O_RDONLY)
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            os.close(fd)
    finally:
        os.close(listener)


def test_the_domain_comes_from_ros_domain_id_and_nothing_is_claimed_without_shm(
    tmp_path, monkeypatch
):
    assert shm_ports.domain_ports(0) == range(7410, 7650)
    assert shm_ports.domain_ports(1) == range(7660, 7900)  # up to the next domain's base
    proc, shm = _fake(tmp_path, {100: ["/dev/shm/fastdds_port9161"]}, [9161])
    monkeypatch.setenv("ROS_DOMAIN_ID", str(DOMAIN))
    assert shm_ports.claim_stale_ports(shm=shm, proc=proc, pid=1).ports == [9161]
    monkeypatch.setenv("ROS_DOMAIN_ID", "8")
    assert shm_ports.claim_stale_ports(shm=shm, proc=proc, pid=1).ports == []
    gone = tmp_path / "no_shm"
    assert shm_ports.claim_stale_ports(DOMAIN, shm=gone, proc=proc, pid=1).ports == []


PEER = """
import rclpy, time
from std_msgs.msg import Int64
rclpy.init()
node = rclpy.create_node("{name}")
node.create_subscription(Int64, "/shm_ports_test", lambda m: None, 10)
pub = node.create_publisher(Int64, "/shm_ports_test", 10)
node.create_timer(0.1, lambda: pub.publish(Int64()))  # into every peer's data port
print("up", flush=True)
while rclpy.ok():
    rclpy.spin_once(node, timeout_sec=0.2)
"""

WALKER_NODE = """
import sys
from walker_ros.ros.node_base import WalkerNode
from walker_ros.ros.process import run_node


class Restarted(WalkerNode):
    def __init__(self):
        super().__init__("restarted_test_node")


sys.exit(run_node(Restarted, "restarted_test_node"))
"""


def _own_ports(pid: int) -> set[int]:
    """The ports whose listener lock ``pid`` holds (/proc/locks against the lock files)."""
    inodes = {}
    for entry in os.scandir(shm_ports.SHM_DIR):
        if m := re.fullmatch(r"fastdds_port(\d+)_el", entry.name):
            try:
                inodes[entry.inode()] = int(m.group(1))
            except OSError:
                continue
    out = set()
    for line in Path("/proc/locks").read_text().split("\n"):
        f = line.split()
        if len(f) > 5 and f[1] == "FLOCK" and f[4] == str(pid):
            ino = int(f[5].split(":")[2])
            if ino in inodes:
                out.add(inodes[ino])
    return out


def test_a_node_started_after_a_kill_does_not_take_the_ports_a_live_writer_still_maps(
    tmp_path, launch
):
    """A killed participant's ports, still mapped by a live one that talked to it, are next in
    line for the next participant on this machine (measured: without the claim the new one took
    both, the graph reader's and the data port). A walker node started then takes others, and
    says which it left."""
    alive = launch("alive", [PYTHON, "-c", PEER.format(name="alive")])
    victim = launch("victim", [PYTHON, "-c", PEER.format(name="victim")])
    poll_until(lambda: "up" in victim.output() and _own_ports(victim.pid), 30, "the victim up")
    theirs = _own_ports(victim.pid)
    assert len(theirs) == 2, theirs  # its data port and its graph reader's port
    poll_until(  # the live node has pushed into both (the graph's node names, at the match)
        lambda: theirs <= set(shm_ports.mapped_ports(skip_pid=victim.pid)),
        30,
        "the live node mapping the victim's ports",
        alive=[alive.proc],
    )
    os.kill(victim.pid, signal.SIGKILL)
    victim.proc.wait(10)
    assert theirs <= set(shm_ports.mapped_ports())  # still mapped, their listener gone
    restarted = launch("restarted", [PYTHON, "-c", WALKER_NODE])
    poll_until(lambda: "]: ready" in restarted.output(), 30, "the node ready", [restarted.proc])
    time.sleep(0.5)
    assert not _own_ports(restarted.pid) & theirs, restarted.output()
    assert _own_ports(restarted.pid), "the node listens on ports of its own"
    said = re.search(r"shared-memory ports ([\d, ]+) were left by", restarted.output())
    assert said and theirs <= {int(p) for p in said.group(1).split(", ")}, restarted.output()
    assert restarted.stop() == 0, restarted.output()


def test_a_segment_left_without_its_lock_file_is_not_taken_over_by_the_recorder(tmp_path, launch):
    """A port segment that outlived its listener and lost its lock file is taken over as it is,
    with its creator's 1 s health check, by the next participant of that port (a fresh-clone CI:
    the recorder's port at 1 s, in a domain the test had just found free - a segment left there
    hours before). The recorder started beside such segments takes ports of its own, at 30 s."""
    from ament_index_python.packages import get_package_prefix

    from walker_ros.cli.run_domain import claim_free_domain
    from walker_ros.ros import transport

    domain = claim_free_domain(probe=True)
    env = {"ROS_DOMAIN_ID": str(domain)}
    left = launch("left", [PYTHON, "-c", PEER.format(name="left")], env=env)
    poll_until(lambda: "up" in left.output() and _own_ports(left.pid), 30, "the first node up")
    orphans = _own_ports(left.pid)
    os.kill(left.pid, signal.SIGKILL)
    left.proc.wait(10)
    for port in orphans:  # the state the CI met: the segments there, their lock files gone
        (shm_ports.SHM_DIR / f"fastdds_port{port}_el").unlink()
        assert (shm_ports.SHM_DIR / f"fastdds_port{port}").exists()
    exe = f"{get_package_prefix('walker_ros')}/lib/walker_ros/recorder_node"
    rec = launch("recorder", [exe, "--ros-args", "-p", f"bag_path:={tmp_path / 'bag'}"], env=env)
    poll_until(lambda: "]: ready" in rec.output() and _own_ports(rec.pid), 30, "the recorder")
    mine = _own_ports(rec.pid)
    assert not mine & orphans, rec.output()
    checks = {p: shm_health_check_ms(shm_ports.SHM_DIR / f"fastdds_port{p}") for p in mine}
    assert all(v == {transport.RECORDER_SHM_HEALTH_CHECK_MS} for v in checks.values()), checks
    assert rec.stop() == 0, rec.output()
