"""The ROS domain of a launcher run: each run of ``walker_stack`` walks in a domain of
its own (a closed world: no other run's or tool's messages reach it) unless the user names one.

The launcher holds an exclusive ``flock`` on ``<tmp>/walker_ros_test_domain_<N>.lock`` for as
long as it (or any node it started) runs - the same lock files the test harness takes for its
sessions - and writes the domain into the run's logs directory (``<bag>.logs/ros_domain_id``),
so that the tools join it: ``walker_push --run BAG`` (or ``--domain N``), ``walker_param --run
BAG``, ``walker_replay --run BAG``. This module reads that file and claims a domain for a tool
(``claim_free_domain``: ``walker_replay``, the test harness); the launcher claims its own the same
way (``stack.claim_domain``, its probe in a child process).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

from walker_ros.cli.common import int_in

#: the file in a run's logs directory that names its domain
DOMAIN_FILE = "ros_domain_id"
#: domains a run may claim: 1-100 (valid for Fast DDS's ports), less scripts/env.sh's default (42)
#: and the benchmarks' (92, 93)
RESERVED = (42, 92, 93)
CANDIDATES = tuple(d for d in range(1, 101) if d not in RESERVED)
MAX_DOMAIN = 232  # ROS 2's limit for ROS_DOMAIN_ID


def lock_path(domain: int) -> Path:
    """The lock of a domain: the file name the test harness has always locked, so that test
    sessions of any checkout and launcher runs never share a domain."""
    return Path(tempfile.gettempdir()) / f"walker_ros_test_domain_{domain}.lock"


_HELD: list = []  # the lock files of the domains this process claimed (released at exit)


def claim_free_domain(start: int | None = None, probe: bool = False) -> int:
    """A domain of ``CANDIDATES`` that no other run, tool or test session on this machine holds,
    locked for as long as this process (and any child that inherits the lock) lives. The search
    starts at one that depends on the process id, so that processes started together do not all
    contend for the first. With ``probe``, a domain in which nodes are found (``others_in``:
    a participant that took no lock) is skipped too. Raises ``RuntimeError`` when every one is
    held."""
    import fcntl

    first = os.getpid() if start is None else start
    for k in range(len(CANDIDATES)):
        domain = CANDIDATES[(first + k) % len(CANDIDATES)]
        f = lock_path(domain).open("a")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        if probe and others_in(domain):
            f.close()
            continue
        _HELD.append(f)
        return domain
    raise RuntimeError(
        "no free ROS domain in 1-100: each is held by a run or a test session "
        f"({lock_path(1).parent})"
    )


def logs_dir(run: Path) -> Path:
    """The logs directory of a run given as its bag directory or its logs directory."""
    if run.name.endswith(".logs"):
        return run
    return run.parent / (run.name + ".logs")


def domain_of_run(run: Path) -> int:
    """The domain a launcher run walks in (its logs directory's ``ros_domain_id``)."""
    from walker_ros.core.sim.input_files import InputFileError, read_regular_file

    f = logs_dir(Path(str(run).rstrip("/") or "/")) / DOMAIN_FILE
    try:
        text = read_regular_file(f, 64, "domain file").decode("utf-8", "replace").strip()
    except InputFileError as exc:
        raise ValueError(
            f"{run} is not a launcher run ({exc}); give the --bag "
            "directory of a run started by walker_stack, or --domain N"
        ) from None
    if not text.isdigit() or not 0 <= int(text) <= MAX_DOMAIN:
        raise ValueError(f"{f} does not hold a ROS domain id (0-{MAX_DOMAIN}): {text[:40]!r}")
    return int(text)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """``--run DIR`` and ``--domain N`` for a tool that joins a run."""
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--run",
        metavar="BAG",
        help="join the launcher run that records BAG (its domain, from BAG.logs/ros_domain_id)",
    )
    g.add_argument(
        "--domain",
        type=int_in(0, MAX_DOMAIN),
        metavar="N",
        help=f"ROS_DOMAIN_ID to use (0-{MAX_DOMAIN})",
    )


def apply(p: argparse.ArgumentParser, args: argparse.Namespace) -> int | None:
    """Set ``ROS_DOMAIN_ID`` (before rclpy is initialised) from ``--run``/``--domain``; the
    domain set, or None when neither was given (the environment's applies)."""
    if args.domain is not None:
        if not 0 <= args.domain <= MAX_DOMAIN:
            p.error(f"--domain must be in 0-{MAX_DOMAIN}")
        domain = args.domain
    elif args.run is not None:
        try:
            domain = domain_of_run(Path(args.run))
        except ValueError as exc:
            p.error(str(exc))
    else:
        return None
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    return domain


def others_in(domain: int, seconds: float = 1.5) -> list[str]:
    """The nodes discovered in ``domain`` within ``seconds`` (a participant that took no lock,
    e.g. a node started by hand with that ROS_DOMAIN_ID: seen in a test here, a stranger's
    stack in a domain the lock said was free)."""
    import time

    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    try:
        node = rclpy.create_node("walker_domain_probe", context=ctx)
        end = time.monotonic() + seconds
        names: list[str] = []
        while time.monotonic() < end:
            names = [
                f"{ns.rstrip('/')}/{n}"
                for n, ns in node.get_node_names_and_namespaces()
                if n != "walker_domain_probe"
            ]
            if names:
                break
            time.sleep(0.05)
        node.destroy_node()
        return names
    finally:
        rclpy.shutdown(context=ctx)


def main(argv: list[str] | None = None) -> int:
    """``python -m walker_ros.cli.run_domain BAG``: print the domain of a launcher run;
    ``... --in-use N``: exit 0 (naming them) if nodes are found in domain N, 1 if none."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) == 2 and args[0] == "--in-use":
        names = others_in(int(args[1]))
        if names:
            print(" ".join(names[:5]))
            return 0
        return 1
    if len(args) != 1 or args[0].startswith("-"):
        print("usage: python -m walker_ros.cli.run_domain BAG", file=sys.stderr)
        return 2
    try:
        print(domain_of_run(Path(args[0])))
    except ValueError as exc:
        print(f"walker_run_domain: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
