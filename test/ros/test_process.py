"""The process life of a node (walker_ros/ros/process.py): run_node's stop on SIGINT/SIGTERM -
a node ends itself when its main thread is stuck, printing where each thread was, instead of
waiting for a launcher's SIGKILL; with STOP_HUNG if its work was not done, with its own status if
only the teardown hung - the exit statuses, and the watch of the launcher's pid."""

from __future__ import annotations

import signal
import subprocess
import time

import pytest
from conftest import PYTHON, ROOT

from walker_ros import exit_codes

NODE = """
import ctypes, sys, time
from walker_ros.ros.node_base import WalkerNode
from walker_ros.ros.process import run_node

libc = ctypes.CDLL(None)


def stuck_in_c():  # a C call that a Python signal handler cannot interrupt for good
    while True:
        libc.usleep(200000)


class Hang(WalkerNode):
    STOP_GRACE_S = 1.0

    def __init__(self):
        super().__init__("hang_test_node")
        self.wall_timer(0.05, self.tick)
        print("spinning", flush=True)

    def tick(self):
        if "{where}" == "callback":
            stuck_in_c()
        if "{where}" == "teardown_after_run_end":
            self.exit_code = 0  # the node's own end (as the run's end makes it), no signal

    def destroy_node(self):
        if "{where}" in ("teardown", "teardown_after_run_end"):
            stuck_in_c()
        if "{where}" == "teardown_holding_the_gil":
            ctypes.PyDLL(None).sleep(60)  # a C call that keeps the GIL: no Python thread runs
        super().destroy_node()

    def on_shutdown(self):
        if "{where}" == "on_shutdown":
            stuck_in_c()
        if "{where}" == "on_shutdown_holding_the_gil":
            ctypes.PyDLL(None).sleep(60)



sys.exit(run_node(Hang, "hang_test_node"))
"""


def _run_and_signal(tmp_path, where: str, sig: int) -> tuple[int, str, float]:
    script = tmp_path / f"hang_{where}.py"
    script.write_text(NODE.replace("{where}", where))
    proc = subprocess.Popen(
        [PYTHON, str(script)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        cwd=ROOT,
    )
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == "spinning"
        time.sleep(0.5)  # in the spin loop (and, for "callback", stuck in the timer)
        t0 = time.monotonic()
        proc.send_signal(sig)
        out, _ = proc.communicate(timeout=30)
        return proc.returncode, out, time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_node_stuck_in_a_callback_ends_itself_after_its_grace_with_stop_hung(tmp_path, sig):
    code, out, took = _run_and_signal(tmp_path, "callback", sig)
    assert code == exit_codes.STOP_HUNG, out
    assert "did not end after signal" in out and "its work was not done" in out
    assert "stuck_in_c" in out  # the stack of the stuck main thread is printed
    assert 0.9 < took < 10, took


def test_a_node_stuck_in_on_shutdown_ends_with_stop_hung(tmp_path):
    code, out, _ = _run_and_signal(tmp_path, "on_shutdown", signal.SIGTERM)
    assert code == exit_codes.STOP_HUNG, out
    assert "on_shutdown" in out


def test_a_node_whose_work_is_done_but_teardown_hangs_ends_with_its_own_status(tmp_path):
    code, out, took = _run_and_signal(tmp_path, "teardown", signal.SIGTERM)
    assert code == exit_codes.OK, out
    assert "its work was done" in out and "destroy_node" in out
    assert took < 10, took


def test_a_teardown_that_holds_the_gil_ends_with_the_nodes_status_and_the_stacks(tmp_path):
    """The stop watch is a Python thread: a C call that keeps the GIL (rclpy's destroy_node at
    6488af3) stops it too. After the watch's deadline faulthandler's C thread prints every
    thread's stack, and the exit timer's ends the process with the node's own status (its work
    was done), long before a launcher's SIGKILL."""
    from walker_ros.ros.process import GIL_HUNG_EXTRA_S, TEARDOWN_GRACE_S

    code, out, took = _run_and_signal(tmp_path, "teardown_holding_the_gil", signal.SIGTERM)
    assert code == exit_codes.OK, out
    assert "Timeout" in out and "destroy_node" in out, out  # faulthandler's dump, with where
    assert "did not end after" not in out  # the Python watch could not run
    assert TEARDOWN_GRACE_S + GIL_HUNG_EXTRA_S < took < 15, took


def test_a_hang_holding_the_gil_before_the_work_is_done_ends_with_stop_hung(tmp_path):
    """The signal's deadline (the node's grace, 1 s here) is set as the signal is seen, before
    on_shutdown hangs holding the GIL: the stacks, then STOP_HUNG, GIL_HUNG_EXTRA_S after it."""
    from walker_ros.ros.process import GIL_HUNG_EXTRA_S

    code, out, took = _run_and_signal(tmp_path, "on_shutdown_holding_the_gil", signal.SIGTERM)
    assert code == exit_codes.STOP_HUNG, out
    assert "Timeout" in out and "on_shutdown" in out, out
    assert 1.0 + GIL_HUNG_EXTRA_S < took < 15, took


def test_the_exit_timer_ends_a_process_holding_the_gil_with_the_status_it_was_given():
    code = (
        "import ctypes\n"
        "from walker_ros.ros.exit_timer import ExitTimer\n"
        "t = ExitTimer()\n"
        "assert t.available\n"
        "t.arm(3, 5.0)\n"
        "t.arm(7, 0.3)\n"  # replaces the first
        "ctypes.PyDLL(None).sleep(30)\n"  # keeps the GIL
    )
    t0 = time.monotonic()
    res = subprocess.run([PYTHON, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert res.returncode == 7, res.stderr
    assert time.monotonic() - t0 < 10
    disarmed = (
        "import time\n"
        "from walker_ros.ros.exit_timer import ExitTimer\n"
        "t = ExitTimer()\n"
        "t.arm(7, 0.2)\n"
        "t.disarm()\n"
        "time.sleep(1.0)\n"
    )
    res = subprocess.run([PYTHON, "-c", disarmed], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


def test_a_node_that_ended_by_itself_and_hangs_in_teardown_ends_with_its_status_unsignalled(
    tmp_path,
):
    """The run's end (or a launcher gone) ends a node's work with no signal: a middleware
    teardown that hangs then must still end within the teardown's grace, with the node's status
    (it used to wait for the launcher's SIGKILL, status 137, which failed the run)."""
    script = tmp_path / "hang_teardown_after_run_end.py"
    script.write_text(NODE.replace("{where}", "teardown_after_run_end"))
    t0 = time.monotonic()
    proc = subprocess.run(
        [PYTHON, str(script)], capture_output=True, text=True, cwd=ROOT, timeout=60
    )
    took = time.monotonic() - t0
    out = proc.stdout + proc.stderr
    assert proc.returncode == exit_codes.OK, out
    assert "did not end after its run's end (its work was done" in out, out
    assert "destroy_node" in out  # where it hung is printed
    assert took < 15, took


def test_a_node_that_is_not_stuck_ends_at_once_and_quietly(tmp_path):
    code, out, took = _run_and_signal(tmp_path, "nowhere", signal.SIGTERM)
    assert code == exit_codes.OK, out
    assert "did not end" not in out
    assert took < 3, took


IDLE_NODE = """
import sys
from walker_ros.ros import process
from walker_ros.ros.node_base import WalkerNode

process.SPIN_BACKSTOP_S = 3600.0  # the spin loop's own timeout cannot end it


class Idle(WalkerNode):
    STOP_GRACE_S = 2.0
    DIAGNOSTICS_PERIOD_S = 3600.0  # nor can a timer: nothing wakes the executor but the signal

    def __init__(self):
        super().__init__("idle_test_node")
        print("spinning", flush=True)


sys.exit(process.run_node(Idle, "idle_test_node"))
"""


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_wakes_an_idle_spin_loop_that_nothing_else_would_wake(tmp_path, sig):
    """The spin loop waits SPIN_BACKSTOP_S per spin_once; the stop watch wakes the executor (a
    one-shot timer it starts), so an idle node ends cleanly. Without the wake the watch would end
    it after STOP_GRACE_S with STOP_HUNG - what the status tells apart, not a time."""
    script = tmp_path / "idle_node.py"
    script.write_text(IDLE_NODE)
    proc = subprocess.Popen(
        [PYTHON, str(script)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT
    )
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == "spinning"
        time.sleep(0.5)  # in the spin loop
        proc.send_signal(sig)
        out, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == exit_codes.OK, out
    assert "did not end" not in out, out


def test_every_exit_status_is_distinct_and_in_the_documented_table():
    codes = [v for k, v in vars(exit_codes).items() if k.isupper() and isinstance(v, int)]
    assert len(codes) == len(set(codes)) and set(codes) == set(exit_codes.DESCRIPTIONS)
    page = (ROOT / "docs" / "cli.md").read_text()
    table = page[page.index("## Exit statuses") : page.index("## Reference")]
    for code in codes:
        assert f"\n| {code} | " in table, code


@pytest.mark.parametrize("use_pidfd", [True, False])
def test_a_node_ends_itself_when_the_launcher_it_was_given_is_killed(tmp_path, use_pidfd):
    """WALKER_LAUNCHER_PID names a process that is not the node's parent (as with a `ros2 run`
    that keeps its own process between): kill -9 of it ends the node as SIGTERM would."""
    import os

    script = tmp_path / "watched.py"
    body = NODE.replace("{where}", "nowhere")
    if not use_pidfd:  # the polling fallback of systems without pidfd_open
        body = "import os\ndel os.pidfd_open\n" + body
    script.write_text(body)
    launcher = subprocess.Popen(["sleep", "120"])
    env = dict(os.environ, WALKER_LAUNCHER_PID=str(launcher.pid))
    proc = subprocess.Popen(
        [PYTHON, str(script)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        cwd=ROOT,
        env=env,
    )
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == "spinning"
        time.sleep(1.0)
        assert proc.poll() is None  # it runs while the launcher does
        t0 = time.monotonic()
        launcher.kill()  # left a zombie until reaped: that counts as gone
        out, _ = proc.communicate(timeout=20)
        took = time.monotonic() - t0
    finally:
        for p in (proc, launcher):
            if p.poll() is None:
                p.kill()
            p.wait()
    assert proc.returncode == exit_codes.OK, out
    assert f"the launcher (pid {launcher.pid}) is gone" in out
    assert took < 3, took
