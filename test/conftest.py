"""Test harness for ROS tests: per-session ROS_DOMAIN_ID, localhost-only discovery, node
executables as subprocesses that are waited for on the graph and stopped by PID."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _claim_domain() -> int:
    """A ROS domain that no other test session or launcher run on this machine uses: each holds an
    exclusive lock on one file per domain for as long as it runs (two sessions used to pick the
    same domain now and then, and their stacks answered each other) - the launcher's own rule
    (walker_ros.cli.run_domain). Domains 42, 92 and 93 are left to scripts/env.sh and the
    benchmarks."""
    from walker_ros.cli.run_domain import claim_free_domain

    return claim_free_domain()


# Before anything imports rclpy: a domain of our own and DDS that stays on this machine.
os.environ["ROS_DOMAIN_ID"] = str(os.environ.get("WALKER_TEST_DOMAIN_ID") or _claim_domain())
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SUBNET"  # confined to 127.0.0.1 by the profile
os.environ["FASTDDS_DEFAULT_PROFILES_FILE"] = str(ROOT / "config" / "fastdds_localhost.xml")
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")


class RosProcess:
    """A node executable in a subprocess, with its output in a log file."""

    def __init__(self, name: str, cmd: list[str], log_dir: Path, env: dict | None = None) -> None:
        self.name = name
        self.log_path = log_dir / f"{name}.log"
        self._log = self.log_path.open("wb")
        full_env = dict(os.environ)
        full_env["PYTHONPATH"] = os.pathsep.join(
            [str(ROOT / "test"), str(ROOT), full_env.get("PYTHONPATH", "")]
        )
        full_env["PYTHONUNBUFFERED"] = "1"
        full_env.update(env or {})
        self.proc = subprocess.Popen(
            cmd, stdout=self._log, stderr=subprocess.STDOUT, env=full_env, cwd=ROOT
        )

    @property
    def pid(self) -> int:
        return self.proc.pid

    def stop(self, timeout: float = 10.0) -> int:
        """SIGINT, then SIGKILL after ``timeout`` seconds; returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        self._log.close()
        return self.proc.returncode

    def output(self) -> str:
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text(errors="replace")


class Graph:
    """The test's own rclpy node, for waiting on the graph and talking to the processes."""

    def __init__(self) -> None:
        import rclpy

        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("walker_test_probe", context=self.context)
        from rclpy.executors import SingleThreadedExecutor

        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, predicate, timeout: float = 30.0, what: str = "condition") -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return
            self.executor.spin_once(timeout_sec=0.05)
        raise TimeoutError(f"timed out after {timeout} s waiting for {what}")

    def wait_for_node(self, name: str, timeout: float = 30.0) -> None:
        self.spin_until(lambda: name in self.node.get_node_names(), timeout, f"node {name}")

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.shutdown(context=self.context)


@pytest.fixture
def ros_graph() -> Iterator[Graph]:
    g = Graph()
    try:
        yield g
    finally:
        g.close()


@pytest.fixture
def launch(tmp_path, request) -> Iterator:
    """Start node processes: ``launch(name, cmd)``; all are stopped at teardown and their logs
    are attached to the report of a failed test."""
    procs: list[RosProcess] = []

    def start(name: str, cmd: list[str], env: dict | None = None) -> RosProcess:
        p = RosProcess(name, cmd, tmp_path, env)
        procs.append(p)
        return p

    yield start
    for p in procs:
        p.stop()
    rep = getattr(request.node, "rep_call", None)
    if rep is not None and rep.failed:
        for p in procs:
            print(f"\n----- log of {p.name} (pid {p.pid}, exit {p.proc.returncode}) -----")
            print(p.output()[-4000:])


#: the process tier (``-m processes``): tests that start ROS nodes or the launcher as processes -
#: signals, kill -9, restarts, domains, the executables themselves. Everything else is the
#: in-process tier (``make test-inproc``: the core, bags, analysis, the tools, and the stack
#: composed in the test's process, test/inproc_stack.py). A test that takes the ``launch``
#: fixture is in the process tier wherever it is.
PROCESS_TIER_MODULES = {
    "test_stack.py", "test_stack_faults.py", "test_stack_inputs.py", "test_stack_isolation.py",
    "test_node_fuzz.py", "test_executables.py", "test_dds_loopback.py", "test_process.py",
    "test_view_node.py", "test_walker_msgs.py", "test_walker_stack_launch.py",
}  # fmt: skip


#: the in-process tier's longest module (``make paper --quick``, about 90 s), started first so
#: that the many short modules fill in at the end
LONGEST_INPROC_MODULES = {"test_paper.py"}


def _in_process_tier(item) -> bool:
    return "launch" not in getattr(item, "fixturenames", ()) and (
        item.path.name not in PROCESS_TIER_MODULES
    )


def pytest_collection_modifyitems(config, items):
    """Mark the process tier, and order the modules: the process tier's first, then the longest
    in-process one. With ``--dist loadfile --no-loadscope-reorder`` the workers take whole
    modules in this order (xdist's own order, by test count, started test_paper.py last)."""
    for item in items:
        if not _in_process_tier(item):
            item.add_marker(pytest.mark.processes)
    items.sort(
        key=lambda item: (_in_process_tier(item), item.path.name not in LONGEST_INPROC_MODULES)
    )  # stable: within a module, tests keep their order


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_makereport(item, call):
    rep = yield
    if rep.when == "call":
        item.rep_call = rep
    return rep


PYTHON = sys.executable
