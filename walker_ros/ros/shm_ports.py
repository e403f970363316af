"""The shared-memory ports a starting node must not take: those a live process still pushes into.

Fast DDS gives every participant exclusive shared-memory ports, named ``fastdds_port<N>`` in
``/dev/shm``, each a segment that writers in other processes map and push into, with a lock file
``fastdds_port<N>_el`` the listener holds (``flock``) while it lives:

- the participant's data port, ``7411 + 250 domain + 2 i`` for the first index ``i`` free (and
  its neighbours: Fast DDS moves on to the next port while one is taken);
- the port of rmw's graph reader (``ros_discovery_info``, which tells every node the node names
  of the others' endpoints): rmw asks for a port of its own ("unique network flow"), and Fast DDS
  takes the first free one of ``7000-7399`` (its port base minus 400) - one range for the whole
  machine, every domain.

A killed node's lock goes with its process, so the next participant to start takes its ports:
Fast DDS finds the segment without a listener (a "zombie"), removes it and creates it anew.
Every live writer that still maps the old segment goes on pushing into it until its watchdog
declares the old port dead; where it does not, nothing it sends reaches the new listener, and
nothing says so. Seen here (fresh-clone CI, docs/reliability.md): a restarted slope estimator
received the simulator's foot strikes and refused every one as "from a publisher unknown to the
graph" for the rest of the run - the simulator's ``ros_discovery_info`` never reached it.

So before a node's participant is made, ``claim_stale_ports`` takes the lock of every such port
a live process other than this one maps while no listener holds it; Fast DDS then finds those
ports taken and moves on to the next free one. Likewise a port whose segment has no lock file
at all (its listener closed while a writer still mapped it, and the segment outlived them):
Fast DDS would take it over as it is, with the health check of whoever created it - 1 s where
the recorder asks for 30 s (``transport``; seen in a fresh-clone CI, a segment left six hours
earlier in the domain the test had just found free). The locks are let go once the
participant exists (``StalePortClaim.release``). Costs one read of ``/proc/<pid>/maps`` per
process (tens of ms on a loaded test machine). Linux only; elsewhere, and where ``/dev/shm`` is
not Fast DDS's, it claims nothing.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

try:
    import fcntl
except ImportError:  # not a POSIX system: nothing is claimed
    fcntl = None  # type: ignore[assignment]

SHM_DIR = Path("/dev/shm")
PROC_DIR = Path("/proc")
#: Fast DDS's default port base and domain gain (the RTPS well-known ports: PB + DG domain + ...)
PORT_BASE, DOMAIN_GAIN = 7400, 250
#: the unique-network-flow ports: Fast DDS's port base minus 400, up to the port base
UNIQUE_FLOW_PORTS = range(PORT_BASE - 400, PORT_BASE)
_MAPPED = re.compile(rb"/dev/shm/fastdds_port(\d+)$", re.M)
_SEGMENT = re.compile(r"fastdds_port(\d+)")


def domain_ports(domain_id: int) -> range:
    """The unicast ports of a domain's participants (offset 10 up to the next domain's base)."""
    base = PORT_BASE + DOMAIN_GAIN * domain_id
    return range(base + 10, base + DOMAIN_GAIN)


def mapped_ports(proc: Path = PROC_DIR, skip_pid: int | None = None) -> dict[int, set[int]]:
    """Port id -> the pids of the live processes that map its segment (under its name: a
    segment already removed shows as "(deleted)" and is not counted; its name may be reused)."""
    out: dict[int, set[int]] = {}
    for entry in os.scandir(proc):
        if not entry.name.isdigit() or int(entry.name) == skip_pid:
            continue
        try:
            with open(os.path.join(entry.path, "maps"), "rb") as f:
                data = f.read()
        except OSError:  # gone meanwhile, or another user's
            continue
        if b"fastdds_port" not in data:
            continue
        for m in _MAPPED.finditer(data):
            out.setdefault(int(m.group(1)), set()).add(int(entry.name))
    return out


@dataclass
class StalePortClaim:
    """The lock files held (``ports``: the port ids) until ``release``."""

    ports: list[int] = field(default_factory=list)
    _fds: list[int] = field(default_factory=list, repr=False)

    def release(self) -> None:
        for fd in self._fds:
            os.close(fd)  # closing the file lets its flock go
        self._fds.clear()

    def __enter__(self) -> StalePortClaim:
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def claim_stale_ports(
    domain_id: int | None = None,
    shm: Path = SHM_DIR,
    proc: Path = PROC_DIR,
    pid: int | None = None,
) -> StalePortClaim:
    """Lock every port of ``domain_ports(domain_id)`` (default: ``ROS_DOMAIN_ID``, else 0) and
    ``UNIQUE_FLOW_PORTS`` whose segment Fast DDS would not make anew: one that a live process
    (not ``pid``, default this one) maps while no listener holds its lock, and one without a lock
    file at all (its listener closed while a writer still mapped it), which Fast DDS takes over
    as it is, with its creator's health check (the recorder's 30 s lost: ``transport``). A lock
    file it lacks is created, as Fast DDS creates it; once let go, the next participant finds
    the port without a listener and makes the segment anew."""
    claim = StalePortClaim()
    if fcntl is None:
        return claim
    if domain_id is None:
        text = os.environ.get("ROS_DOMAIN_ID", "").strip()
        domain_id = int(text) if text.isdigit() else 0  # rclpy refuses a bad one itself
    if not shm.is_dir() or not proc.is_dir():
        return claim
    wanted = set(domain_ports(domain_id)) | set(UNIQUE_FLOW_PORTS)
    segments = {int(m.group(1)) for m in map(_SEGMENT.fullmatch, os.listdir(shm)) if m}
    candidates = {p: (shm / f"fastdds_port{p}_el").exists() for p in sorted(segments & wanted)}
    # who maps what matters only for a port with a lock file (the /proc scan is most of the cost)
    me = os.getpid() if pid is None else pid
    mapped = set(mapped_ports(proc, skip_pid=me)) if any(candidates.values()) else set()
    for port, has_lock_file in candidates.items():
        lock = shm / f"fastdds_port{port}_el"
        if has_lock_file and port not in mapped:
            continue  # a dead listener's port nobody maps: Fast DDS makes it anew itself
        try:
            fd = os.open(lock, os.O_RDONLY | os.O_CREAT, 0o666)
        except OSError:  # not ours to lock (another user's), or the directory is read-only
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # a live listener holds it: Fast DDS will not take it anyway
            os.close(fd)
            continue
        claim.ports.append(port)
        claim._fds.append(fd)
    return claim
