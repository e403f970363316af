"""A walker node's process life: start ROS, build the node(s), spin until they end or a signal
arrives, end cleanly (status 2 and one clear line on bad configuration), never hang.

``run_node`` (one node in its process, as ``ros2 run walker_ros <exe>`` starts it) and
``run_nodes`` (several on one executor: ``walker_ros.ros.container``); the SIGINT/SIGTERM
handling that only asks the loop to stop and ends a process that does not (``_StopSignals``);
the watch of the launcher's pid (``watch_launcher``); the executor (``make_executor``).
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from walker_ros import exit_codes
from walker_ros.ros import ownership, shm_ports, transport
from walker_ros.ros.exit_timer import ExitTimer
from walker_ros.ros.node_base import EXIT_CONFIG, EXIT_OK, WalkerNode
from walker_ros.ros.params import ConfigError, set_command_line


def run_node(factory: Callable[[], WalkerNode], prog: str, argv: list[str] | None = None) -> int:
    """Start ROS, build the node, spin until it sets ``exit_code`` or a signal arrives: one node
    in its process, as ``ros2 run walker_ros <exe>`` starts it (``run_nodes`` with one)."""
    return run_nodes([(factory, prog)], prog, argv)


def run_nodes(
    components: list[tuple[Callable[..., WalkerNode], str]],
    prog: str,
    argv: list[str] | None = None,
    cli_args: list[str] | None = None,
) -> int:
    """Start ROS, build every component (``(node class, its program name)``), add them all to one
    executor and spin until every node has set ``exit_code`` or a signal arrives.

    ``cli_args``: the ``--ros-args`` each component is built with (None: the process's command
    line, as for one node). SIGINT and SIGTERM stop the loop at once (``_StopSignals`` wakes
    the executor); a node class with ``DRAIN_S > 0`` (the recorder) first keeps taking queued
    messages for ``DRAIN_S`` seconds, so nothing already sent is lost. Then each node's
    ``on_shutdown`` runs, those that drain last. The status: the first node's (the simulator's,
    in a container that holds it) unless another node failed (not 0 and not DATA_LOST), whose
    status it then is.
    """
    args = sys.argv if argv is None else argv
    if "-h" in args[1:] or "--help" in args[1:]:
        return _help(components[0][0], prog)
    factories = [f for f, _ in components]
    drain_s = max(float(getattr(f, "DRAIN_S", 0.0)) for f in factories)
    set_command_line(args)
    grace_s = max(float(getattr(f, "STOP_GRACE_S", STOP_GRACE_S)) for f in factories)
    stop = _StopSignals(prog, grace_s=drain_s + grace_s)
    claim = shm_ports.StalePortClaim()  # nothing held yet
    try:
        ownership.owner_check_mode()  # a bad WALKER_ROS_OWNER_CHECKS: refused at once
        # Our own SIGINT/SIGTERM handling: it only asks the loop below to stop, so the context is
        # never shut down under a spinning executor (seen to hang the EventsExecutor).
        stop.install()
        watch_launcher(prog)
        if all(getattr(f, "OWN_DDS_PROFILE", False) for f in factories):  # the recorder alone
            transport.use_recorder_profile()
        # Ports left by participants gone (a killed one's that a live writer still pushes into, a
        # segment without its lock file) are held until this process's participant exists (made
        # with the first node), so that it takes others (shm_ports).
        claim = shm_ports.claim_stale_ports()
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        executor = make_executor()
    except Exception as exc:  # e.g. a --params-file that is missing or not YAML
        claim.release()
        print(
            f"{prog}: cannot start: {exc}\n{prog}: check the --ros-args (and that every "
            "--params-file exists and is valid YAML)",
            file=sys.stderr,
        )
        return EXIT_CONFIG
    nodes: list[tuple[WalkerNode, str]] = []
    code = EXIT_OK
    for factory, name in components:
        try:
            node = factory() if cli_args is None else factory(cli_args=cli_args)
        except ConfigError as exc:
            print(f"{name}: {exc}", file=sys.stderr)
            code = EXIT_CONFIG
            break
        nodes.append((node, name))
    claim.release()
    if claim.ports and nodes:
        nodes[0][0].get_logger().info(
            f"shared-memory ports {', '.join(map(str, claim.ports))} were left by participants "
            "gone (a live writer still maps them, or their lock file is missing): this "
            "participant took others (docs/reliability.md)"
        )
    if code == EXIT_CONFIG:
        for node, _ in nodes:
            node.destroy_node()
        nodes = []
    for node, _ in nodes:
        details = node.ready_details()
        node.get_logger().info("ready" + (f": {details}" if details else ""))
        executor.add_node(node)
    if nodes:
        # The loop below ends on a node's exit_code (set in a callback: spin_once returns after
        # it) or on a signal, whose watch thread wakes the executor by starting this one-shot
        # timer (neither executor's wake() ends a spin_once, nor does the EventsExecutor take
        # guard conditions); the timeout is only a backstop (a loop that woke four times a
        # second for nothing was part of every idle node's CPU).
        wake = nodes[0][0].wall_timer(1e-3, lambda: wake.cancel())
        wake.cancel()
        stop.wake = wake.reset
        wait = SPIN_BACKSTOP_S
        crashed = False
        try:
            while rclpy.ok() and stop.signum is None and any(n.exit_code is None for n, _ in nodes):
                executor.spin_once(timeout_sec=wait)
            if stop.signum is not None:
                end = time.monotonic() + drain_s
                while time.monotonic() < end:
                    executor.spin_once(timeout_sec=0.02)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        except Exception as exc:  # a bug in a callback: say so in one line, keep the traceback
            import traceback

            print(f"{prog}: crashed: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
            traceback.print_exc()
            crashed = True
        finally:
            stop.wake = None
            codes = _shut_down(nodes)
            code = exit_codes.CRASH if crashed else _combined(codes, nodes)
            stop.work_done(code)
            executor.shutdown()
            for node, _ in nodes:
                node.destroy_node()
    if rclpy.ok():
        rclpy.shutdown()
    stop.ended()
    return code


def _shut_down(nodes: list[tuple[WalkerNode, str]]) -> list[int]:
    """Each node's ``on_shutdown`` (those that drain - the recorder - last), its 'published' line
    and its status."""
    order = sorted(nodes, key=lambda item: float(getattr(item[0], "DRAIN_S", 0.0)) > 0)
    for node, _ in order:
        node.on_shutdown()
    codes = []
    for node, name in nodes:
        sent = {
            k[len("published ") :]: v
            for k, v in node.counters.items()
            if k.startswith("published ")
        }
        if sent:  # what this node says it sent, for checking recordings against
            print(
                f"{name}: published " + ", ".join(f"{t} {n}" for t, n in sorted(sent.items())),
                flush=True,
            )
        if node.profile is not None:
            print("\n".join(node.profile.lines(node.get_fully_qualified_name())), flush=True)
        codes.append(node.exit_code if node.exit_code is not None else EXIT_OK)
    return codes


def _combined(codes: list[int], nodes: list[tuple[WalkerNode, str]]) -> int:
    """One status for a process of several nodes (see ``run_nodes``)."""
    failed = [
        (c, name)
        for c, (_, name) in zip(codes[1:], nodes[1:], strict=True)
        if c not in (EXIT_OK, exit_codes.DATA_LOST)
    ]
    if len(nodes) > 1:
        for c, name in failed:
            print(f"{name}: ended with status {c}", file=sys.stderr, flush=True)
    if failed and codes[0] in (EXIT_OK, exit_codes.FELL):
        return failed[0][0]
    if codes[0] == EXIT_OK and exit_codes.DATA_LOST in codes:
        return exit_codes.DATA_LOST
    return codes[0]


#: seconds a node may take to end after SIGINT/SIGTERM (beyond its DRAIN_S) before it is ended
#: by force (a node class may set its own); below the launcher's 10 s before SIGKILL, so that what
#: hung is printed first
STOP_GRACE_S = 5.0
#: seconds the process may take to end once its work is done (on_shutdown ran)
TEARDOWN_GRACE_S = 2.0
#: seconds after the stop watch's own deadline at which faulthandler's C thread prints every
#: thread's stack, and ``exit_timer`` ends the process with the status the watch would have
#: given (half a second later): for a hang in which the stop watch itself cannot run (a C call
#: that holds the GIL)
GIL_HUNG_EXTRA_S = 2.0
#: what ``_StopSignals.work_done`` writes to the wake-up socket (signal numbers start at 1)
WORK_DONE_BYTE = b"\x00"
#: the spin loop's timeout: only a backstop, a signal wakes the executor at once
SPIN_BACKSTOP_S = 2.0


class _StopSignals:
    """SIGINT and SIGTERM for ``run_node``: a handler that only asks the spin loop to stop, and a
    thread that makes sure the process ends.

    A Python signal handler runs only when the main thread is executing Python; a node whose main
    thread is stuck in the middleware would never see the signal (measured: a node that had not
    stopped 10 s after SIGTERM was killed by the launcher, which failed the run). So the signal
    also wakes a thread of its own (``signal.set_wakeup_fd``: the interpreter's C-level handler
    writes the signal number to a socket, whichever thread took the signal). If the node's work is
    not done ``grace_s`` after the signal, or the process has not ended ``TEARDOWN_GRACE_S``
    after its work was done (``on_shutdown`` ran: the bag is closed, everything sent; only the
    middleware's teardown or the interpreter's exit hangs), the thread prints every thread's stack
    and ends the process with ``os._exit``: with ``exit_codes.STOP_HUNG`` in the first case, the
    node's own status in the second. A second signal ends the process at once the same way.
    The watch is a Python thread: it cannot run while another thread holds the GIL in a C call
    that never returns (a middleware teardown that waits on a thread that waits for the GIL).
    So each deadline is also given, ``GIL_HUNG_EXTRA_S`` later, to C threads that need no GIL:
    ``faulthandler.dump_traceback_later`` prints the stacks, and ``exit_timer.ExitTimer`` ends the
    process half a second after with the watch's status - ``STOP_HUNG``, or the node's own once
    its work is done (where the exit timer is not available, faulthandler ends it with status
    1). The CI at 2d46643 saw such a node hang until the launcher's SIGKILL, without a word; the
    one at 6488af3 printed it: rclpy's ``destroy_node``, after the work was done. The teardown's
    deadline is set before the teardown starts; a signal's is set by the handler or the watch,
    whichever runs first - so a hang that already holds the GIL when the signal arrives, before
    any Python code has seen it, is still left to the launcher's SIGKILL.

    The teardown's grace holds also for a node that ended by itself (the run's end, its
    launcher gone) and got no signal: ``work_done`` wakes the thread with a 0 byte (no signal has
    number 0). Without that a teardown hang after the run's end lasted until the launcher's
    SIGKILL, which the ignored SIGTERM could not shorten (status 137, the run failed)."""

    def __init__(self, prog: str, grace_s: float) -> None:
        self.prog = prog
        self.grace_s = grace_s
        self.signum: int | None = None
        self.code: int | None = None  # set once the node's work is done
        self._ended = threading.Event()
        self._done_at: float | None = None
        self._sockets: tuple | None = None  # the wake-up socket pair, once installed
        self._signal_armed = False  # the GIL-free backstop set for the first signal
        self._exit_timer = ExitTimer()
        #: wakes run_nodes' spin loop (a one-shot timer's reset), once the executor exists
        self.wake: Callable[[], None] | None = None

    def install(self) -> None:
        import socket

        def on_signal(signum, _frame) -> None:
            self._arm_for_signal()
            self.signum = signum

        signal.signal(signal.SIGINT, on_signal)  # raises ValueError off the main thread
        signal.signal(signal.SIGTERM, on_signal)
        rfd, wfd = socket.socketpair()
        wfd.setblocking(False)
        signal.set_wakeup_fd(wfd.fileno(), warn_on_full_buffer=False)
        self._sockets = (rfd, wfd)  # kept open for the life of the process
        threading.Thread(target=self._watch, args=(rfd,), daemon=True, name="stop").start()

    def work_done(self, code: int) -> None:
        """The node's work is done (bag closed, everything sent): from now on SIGINT/SIGTERM are
        ignored - a launcher stopping what is left may signal a node that ends by itself, and
        the interpreter's finalisation puts back the default action (which ended such a node
        with status 143); the watch thread still ends a teardown that hangs."""
        self.code = code
        self._done_at = time.monotonic()
        self._backstop(TEARDOWN_GRACE_S, code)
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if self._sockets is not None:
            try:
                self._sockets[1].send(WORK_DONE_BYTE)  # the watch times the teardown from now
            except OSError:
                pass  # the buffer is full of signal numbers: the thread is awake anyway

    def ended(self) -> None:
        self._ended.set()

    def _arm_for_signal(self) -> None:
        """The backstop for the first signal (the handler or the watch, whichever runs first;
        not once the work is done: the teardown's deadline holds then)."""
        if not self._signal_armed and self.code is None:
            self._signal_armed = True
            self._backstop(self.grace_s, exit_codes.STOP_HUNG)

    def _backstop(self, deadline_s: float, status: int) -> None:
        """The GIL-free end of the process, ``GIL_HUNG_EXTRA_S`` after the stop watch's
        ``deadline_s``: the stacks printed, then ``status`` (each call replaces the previous one;
        a process that ends first is not touched)."""
        import faulthandler

        after = deadline_s + GIL_HUNG_EXTRA_S
        timed = self._exit_timer.arm(status, after + 0.5)
        try:
            faulthandler.dump_traceback_later(
                after, exit=not timed, file=sys.__stderr__ or sys.stderr
            )
        except (AttributeError, ValueError, OSError, RuntimeError):
            pass  # no stderr with a file descriptor: the exit timer (or the stop watch) alone

    def _watch(self, rfd) -> None:
        """Sleep until a signal or the end of the node's work, then until its grace is over."""
        signal_at: float | None = None
        while True:
            now = time.monotonic()
            done_at = self._done_at
            if done_at is not None:
                timeout: float | None = done_at + TEARDOWN_GRACE_S - now
            elif signal_at is not None:
                timeout = signal_at + self.grace_s - now
            else:
                timeout = None  # nothing to time yet: no wake-ups while the node runs
            if timeout is not None and timeout <= 0:
                break
            rfd.settimeout(timeout)
            try:
                got = rfd.recv(1)
            except TimeoutError:
                continue
            if not got:
                return  # the socket was closed: the process is ending
            if got == WORK_DONE_BYTE:
                continue
            if signal_at is not None:
                break  # a second signal
            signal_at = time.monotonic()
            self._arm_for_signal()  # the main thread may be in a C call: its handler waits
            if self.signum is None:
                self.signum = got[0]
            self._wake_loop()
        self._force()  # unless the process ended first (this thread is a daemon)

    def _wake_loop(self) -> None:
        """Make the spin loop look at ``signum`` now (its handler, too, runs only once the main
        thread is back in Python)."""
        if self.wake is not None:
            try:
                self.wake()
            except Exception:  # the loop is already ending and its timer gone
                pass

    def _force(self) -> None:
        import faulthandler
        import os

        faulthandler.cancel_dump_traceback_later()  # this end, with its own status, first
        self._exit_timer.disarm()
        work = "its work was done" if self.code is not None else "its work was not done"
        if self._ended.is_set():
            work += ", run_node had returned"
        after = f"signal {self.signum}" if self.signum is not None else "its run's end"
        print(
            f"{self.prog}: did not end after {after} ({work}); ending it now. "
            "Where each thread was:",
            file=sys.stderr,
            flush=True,
        )
        faulthandler.dump_traceback(file=sys.stderr, all_threads=True)
        sys.stdout.flush()
        os._exit(self.code if self.code is not None else exit_codes.STOP_HUNG)


#: environment variable naming the launcher's pid (walker_stack sets it): a node ends
#: itself (as on SIGTERM: the recorder drains and closes its bag) when that process is gone
LAUNCHER_PID_ENV = "WALKER_LAUNCHER_PID"


def watch_launcher(prog: str) -> int | None:
    """If ``WALKER_LAUNCHER_PID`` names a process, end this node with SIGTERM once it has gone.

    A parent-death signal (``PR_SET_PDEATHSIG``) would only see the node's direct parent, which
    need not be the launcher (``ros2 run`` of a full install keeps its own process between
    them), so the launcher names itself. Linux ``pidfd_open`` is woken the moment it exits
    (zombie or not, and immune to its pid being reused); elsewhere the pid is polled every
    0.5 s. Returns the pid watched, or None."""
    import os

    text = os.environ.get(LAUNCHER_PID_ENV, "").strip()
    if not text:
        return None
    try:
        pid = int(text)
    except ValueError:
        print(f"{prog}: ignoring {LAUNCHER_PID_ENV}={text!r} (not a pid)", file=sys.stderr)
        return None
    if pid <= 1:
        return None

    def gone() -> None:
        os.kill(os.getpid(), signal.SIGTERM)  # first: the line below can fail (see _say)
        _say(f"{prog}: the launcher (pid {pid}) is gone; stopping")

    def watch() -> None:
        try:
            fd = os.pidfd_open(pid)
        except ProcessLookupError:
            gone()
            return
        except (AttributeError, OSError):
            fd = None
        if fd is not None:
            import select

            poller = select.poll()
            poller.register(fd, select.POLLIN)
            while not poller.poll(None):
                pass
            gone()
            return
        while _alive(pid):
            time.sleep(0.5)
        gone()

    threading.Thread(target=watch, daemon=True, name="launcher-watch").start()
    return pid


def _say(line: str) -> None:
    """Print ``line`` on stderr. A node whose output is a pipe (walker_stack's nodes write their
    own log files, but another launcher or a `| tee` may pipe them) finds the pipe broken once
    its reader is gone (SIGPIPE is ignored: the write raises): from then on this process's output
    goes to /dev/null, so that no later line - the 'published' counts, a log line - fails the
    node's own end. (The line used to come before the SIGTERM it announced: the write raised, the
    watch thread died, and a simulator whose launcher was killed ran on for good.)"""
    import os

    try:
        print(line, file=sys.stderr, flush=True)
    except OSError:
        null = os.open(os.devnull, os.O_WRONLY)
        for fd in (1, 2):
            os.dup2(null, fd)
        os.close(null)


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists and has not exited (a zombie has)."""
    import os

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return True


def make_executor():
    """rclpy's EventsExecutor (the default: the owner checks are graph-based and need no message
    info), or the SingleThreadedExecutor with ``WALKER_ROS_EXECUTOR=single`` and always with
    ``WALKER_ROS_OWNER_CHECKS=message`` (per-message publisher checks need its message info)."""
    import os

    chosen = os.environ.get("WALKER_ROS_EXECUTOR", "events")
    if chosen not in ("events", "single"):
        raise ValueError(f"WALKER_ROS_EXECUTOR={chosen!r} is not one of events, single")
    if chosen == "single" or ownership.owner_check_mode() == "message":
        return SingleThreadedExecutor()
    from rclpy.experimental import EventsExecutor

    return EventsExecutor()


def _help(factory, prog: str) -> int:
    cls = factory if isinstance(factory, type) else None
    doc = (cls.__doc__ or "").strip() if cls else ""
    print(f"usage: {prog} [--ros-args --params-file FILE -p NAME:=VALUE ...]\n")
    if doc:
        print(doc + "\n")
    if cls is not None:
        print("parameters:")
        for s in cls.PARAMS:
            unit = f"; unit {s.unit}" if s.unit else ""
            print(
                f"  {s.name} (default {s.default_text()}; allowed {s.allowed()}{unit}): "
                f"{s.description}"
            )
    return EXIT_OK
