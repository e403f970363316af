"""walker_stack: run the walker node stack on one scenario and record the run to a bag.

    walker_stack --scenario FILE --bag DIR [--steps N] [--mode lockstep|realtime] [--lambda L]
                 [--domain N] [--composed] [--print-commands]

Starts the nodes of the stack's one table (``stack_params.STACK_NODES``; the launch file
``launch/walker_stack.launch.py`` uses the same table) with ``ros2 run walker_ros <exe>``, each
with ``--ros-args --params-file`` ``config/walker.yaml``, ``config/<node>.yaml`` and an overlay
that gives every node the scenario file. ``sim_node`` waits until the graph is connected, walks,
and ends the run (``/walker/run_end``); every node ends with it, and the launcher stops what is
left (SIGTERM, the recorder last, so that it writes what is still queued).

Before anything is created, the arguments, the scenario and the installation are checked (a
refusal is one line and status 2, and leaves nothing behind). DIR and DIR.logs/ (node logs, the
overlay) are then created and must not exist: of two runs given one ``--bag`` exactly one gets it
(``mkdir`` is atomic), and nothing recorded is ever written over. The run walks in a ROS domain of
its own: the first free one of 1-100 (a lock no other run or test session holds, and no node
found in it), printed and written to ``DIR.logs/ros_domain_id`` (``walker_push --run DIR`` joins
it), unless ``--domain N`` names one or you exported ``ROS_DOMAIN_ID`` (not ``scripts/env.sh``'s
default). The lock is inherited by every node, so the domain stays taken while any of them lives.

A controller that dies (a crash, kill -9) is started again, at most ``WALKER_STACK_RESTARTS`` (3)
times each; meanwhile ``sim_node`` walks its steps on the fallback and control resumes at the
restarted node's first answer. A node refused at start (status 2) or out of disk (7), the
recorder, and a node past its restarts stop the run. ``WALKER_STACK_EXTRA_PARAMS=FILE`` adds a
parameters file of your own, applied last. ``--composed`` runs the control loop's nodes in one
process (``walker_container``, one executor; ``stack_params.COMPOSED_GROUPS``) and the recorder in
its own; a crash of that process then ends the run (no per-node restart). ``--print-commands``
prints each process's command line (and writes the overlay) without starting any.

Exit status (``walker_ros/exit_codes.py``): 0 walked, 3 the walker fell, 2 bad arguments,
scenario or installation, 7 the recorder's disk is full (``walker_bag repair DIR``), 9 messages
never reached the recorder (the bag's gap records say which; also when the walker fell), 1 a node
failed (its last lines are printed), 130 interrupted (Ctrl-C or SIGTERM: every node is stopped,
the bag closed; no process is left behind).
"""

from __future__ import annotations

import argparse
import fcntl
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Protocol

from walker_ros import exit_codes
from walker_ros.cli import run_domain
from walker_ros.cli.common import ArgumentParser, int_in, lambda_in_range
from walker_ros.cli.stack_params import CONTAINER, SHARED_PARAMS_FILE, dump_params, processes_for

PROG = "walker_stack"
RESTARTS_ENV = "WALKER_STACK_RESTARTS"
EXTRA_PARAMS_ENV = "WALKER_STACK_EXTRA_PARAMS"
LAUNCHER_PID_ENV = "WALKER_LAUNCHER_PID"  # every node ends itself when this process is gone
DEFAULT_RESTARTS = 3
POLL_S = 0.2  # how often the launcher looks at its processes
END_GRACE_S = 10.0  # after the sim: how long the others get to end by themselves (run_end)
STOP_GRACE_S = 10.0  # after SIGTERM, before SIGKILL (a node prints where it hung after 5 s)
RECORDER_STOP_GRACE_S = 30.0  # the recorder drains and closes the bag (it ends itself at 25.5 s)
INTERRUPTED = 130  # the shell's status for a run ended by SIGINT


class Refused(Exception):
    """The run is refused before anything starts: one line, BAD_INPUT."""


class Interrupted(Exception):
    """SIGINT or SIGTERM reached the launcher."""


# -- processes -----------------------------------------------------------------------------


class Proc(Protocol):
    """What the launcher needs of a started process (``subprocess.Popen``, or a test's fake)."""

    pid: int

    def poll(self) -> int | None: ...

    def send_signal(self, sig: int) -> None: ...


@dataclass(frozen=True)
class ProcessSpec:
    name: str  # a node's name, or a container's first node's
    command: list[str]
    restartable: bool  # a controller; not the recorder, the sim or a container


Spawn = Callable[[ProcessSpec, "int | None"], Proc]  # (the process, None or the status it
# is restarted after)


def node_commands(
    control: str, composed: bool, config: Path, overlay: Path, extra: str | None
) -> list[ProcessSpec]:
    """The processes of a run, in start order (the recorder first, the sim last)."""
    specs = []
    for name, exe, members in processes_for(control, composed):
        args = [m.name for m in members] if exe == CONTAINER else []
        args += ["--ros-args", "--params-file", str(config / SHARED_PARAMS_FILE)]
        for m in members:
            args += ["--params-file", str(config / m.params_file)]
        args += ["--params-file", str(overlay)]
        if extra:  # your own overrides, applied last
            args += ["--params-file", extra]
        restartable = exe != CONTAINER and name not in ("recorder", "sim")
        specs.append(ProcessSpec(name, ["ros2", "run", "walker_ros", exe, *args], restartable))
    return specs


def _follow(log: IO[bytes], proc: subprocess.Popen, sink: IO[bytes] | None) -> None:
    """The sim's log, from where ``log`` stands, copied to ``sink`` (the launcher's standard
    output) as it grows, until the sim has ended and all it wrote is copied.

    The sim writes its log itself, as every node does: a pipe through the launcher broke when the
    launcher was killed, and the sim's next line raised (SIGPIPE is ignored) - its launcher
    watch died on that line and the sim ran on for good, its log cut at the kill."""
    while True:
        ended = proc.poll() is not None
        chunk = log.read(65536)
        if chunk and sink is not None:
            try:
                sink.write(chunk)
                sink.flush()
            except (OSError, ValueError):  # a closed terminal or pipe: the log has it anyway
                sink = None
        if not chunk:
            if ended:
                return
            time.sleep(FOLLOW_POLL_S)


#: how often the launcher looks for new lines in the sim's log while it runs
FOLLOW_POLL_S = 0.1


_COPIERS: list[threading.Thread] = []  # the threads copying the sim's output (joined at the end)


def process_spawner(logs: Path, env: dict[str, str], keep_fds: tuple[int, ...]) -> Spawn:
    """Start a process in its own process group (Ctrl-C at the terminal reaches the launcher,
    which stops the nodes in order), its output in ``logs/<name>.log`` (a restart appends, so
    the first run's log is kept), written by the process itself; the sim's log is also followed
    onto the launcher's standard output."""

    def spawn(spec: ProcessSpec, restarted_after: int | None) -> Proc:
        log_path = logs / f"{spec.name}.log"
        with open(log_path, "wb" if restarted_after is None else "ab") as log:
            if restarted_after is not None:
                log.write(f"{PROG}: --- restarted after status {restarted_after} ---\n".encode())
                log.flush()
            start = log.tell()
            proc = subprocess.Popen(
                spec.command, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                env=env, pass_fds=keep_fds, process_group=0,
            )  # fmt: skip
        if spec.name != "sim":
            return proc
        follow_from = open(log_path, "rb")  # closed by the following thread
        follow_from.seek(start)
        out = getattr(sys.stdout, "buffer", None)

        def follow() -> None:
            with follow_from:
                _follow(follow_from, proc, out)

        copier = threading.Thread(target=follow, name="sim-output", daemon=True)
        copier.start()
        _COPIERS.append(copier)
        return proc

    return spawn


# -- the run ---------------------------------------------------------------------------------


@dataclass
class StackRun:
    """Start, watch, restart and stop the processes of one run; ``run()`` gives its status.

    Pure process bookkeeping: the processes come from ``spawn`` (real ones, or a test's fakes),
    time from ``sleep``/``monotonic``, messages go to ``say``."""

    specs: list[ProcessSpec]
    spawn: Spawn
    logs: Path
    restart_limit: int = DEFAULT_RESTARTS
    say: Callable[[str], None] = lambda text: print(text, file=sys.stderr, flush=True)
    sleep: Callable[[float], None] = time.sleep
    monotonic: Callable[[], float] = time.monotonic
    procs: dict[str, Proc] = field(default_factory=dict)
    restarts: dict[str, int] = field(default_factory=dict)
    ended: dict[str, int] = field(default_factory=dict)  # name -> status, ended by themselves
    statuses: dict[str, int] = field(default_factory=dict)  # every status collected

    def start(self) -> None:
        for spec in self.specs:
            self.procs[spec.name] = self.spawn(spec, None)

    def _status(self, name: str) -> int | None:
        if name in self.statuses:
            return self.statuses[name]
        st = self.procs[name].poll()
        if st is not None:
            st = 128 - st if st < 0 else st  # killed by a signal: the shell's 128 + N
            self.statuses[name] = st
        return st

    def _last_lines(self, name: str, n: int = 5) -> str:
        try:
            lines = (self.logs / f"{name}.log").read_text(errors="replace").splitlines()
        except OSError:
            return ""
        return "\n".join("  " + line for line in lines[-n:])

    def watch(self) -> int:
        """Until the sim exits: restart a controller that died, end the run if another process
        failed. The sim's status, or raises ``RunFailed``."""
        while True:
            sim = self._status("sim")
            if sim is not None:
                return sim
            for spec in self.specs:
                name = spec.name
                if name == "sim" or name in self.ended:
                    continue
                st = self._status(name)
                if st is None:
                    continue
                if st == exit_codes.OK or (name == "recorder" and st == exit_codes.DATA_LOST):
                    self.ended[name] = st  # it ended with the run (/walker/run_end), work done
                    continue
                n = self.restarts.get(name, 0)
                if (
                    spec.restartable
                    and st not in (exit_codes.BAD_INPUT, exit_codes.DISK_FULL)
                    and n < self.restart_limit
                ):
                    self.restarts[name] = n + 1
                    self.say(
                        f"{PROG}: {name} exited (status {st}); restarting it ({n + 1} of "
                        f"{self.restart_limit}); the sim walks on the fallback until it answers"
                    )
                    del self.statuses[name]
                    self.procs[name] = self.spawn(spec, st)
                    continue
                if n > 0:
                    self.say(f"{PROG}: {name} was restarted {n} time(s) already")
                self.say(
                    f"{PROG}: {name} exited early (status {st}), stopping the other nodes; its "
                    f"last lines ({self.logs / (name + '.log')}):\n{self._last_lines(name)}"
                )
                code = exit_codes.DISK_FULL if st == exit_codes.DISK_FULL else exit_codes.CRASH
                raise RunFailed(code)
            self.sleep(POLL_S)

    def _wait_gone(self, names: list[str], seconds: float) -> None:
        end = self.monotonic() + seconds
        while self.monotonic() < end:
            if all(self._status(n) is not None for n in names):
                return
            self.sleep(0.1)
        for n in names:
            if self._status(n) is None:
                self.say(f"{PROG}: {n} did not stop on SIGTERM; killing it")
                self._signal(n, signal.SIGKILL)
        end = self.monotonic() + 5.0
        while self.monotonic() < end and any(self._status(n) is None for n in names):
            self.sleep(0.05)

    def _signal(self, name: str, sig: int) -> None:
        try:
            self.procs[name].send_signal(sig)
        except (ProcessLookupError, OSError):
            pass

    def stop_all(self) -> None:
        """SIGTERM every process still running, the recorder last (it drains), then SIGKILL
        what is left. SIGTERM, not SIGINT: a node still importing ends quietly on SIGTERM, where
        SIGINT would print a KeyboardInterrupt traceback; a running node treats both alike. The
        others are waited for together (one deadline)."""
        others = [n for n in self.procs if n != "recorder" and self._status(n) is None]
        for n in others:
            self._signal(n, signal.SIGTERM)
        if others:
            self._wait_gone(others, STOP_GRACE_S)
        if "recorder" in self.procs and self._status("recorder") is None:
            self._signal("recorder", signal.SIGTERM)
            self._wait_gone(["recorder"], RECORDER_STOP_GRACE_S)

    def finish(self, sim_status: int) -> int:
        """After the sim: let the others end with the run, stop the rest, and the run's status."""
        end = self.monotonic() + END_GRACE_S
        while self.monotonic() < end:
            for name in self.procs:
                if name != "sim" and name not in self.ended and self._status(name) is not None:
                    self.ended[name] = self._status(name)  # type: ignore[assignment]
            if all(n in self.ended for n in self.procs if n != "sim"):
                break
            self.sleep(0.1)
        by_itself = set(self.ended)
        self.stop_all()
        failed, data_lost, disk_full = [], False, False
        for name in self.procs:
            if name == "sim":
                continue
            st = self._status(name)
            if name == "recorder" and st == exit_codes.DATA_LOST:
                data_lost = True  # gaps recorded
                continue
            if st != exit_codes.OK:
                failed.append(f"{name} (status {st})")
            disk_full |= name == "recorder" and st == exit_codes.DISK_FULL
        self._print_recorder_summary()
        if failed:
            self.say(f"{PROG}: node(s) failed: {', '.join(failed)}; logs in {self.logs}")
            return exit_codes.DISK_FULL if disk_full else exit_codes.CRASH
        if (
            "recorder" in self.procs
            and "recorder" not in by_itself
            and sim_status in (exit_codes.OK, exit_codes.FELL)
        ):
            self.say(
                f"{PROG}: the recorder never received the end of the run (/walker/run_end); "
                "the bag may lack its last messages"
            )
            data_lost = True
        if data_lost:  # before a fall: what the bag says of the walk is incomplete
            if sim_status == exit_codes.FELL:
                self.say(f"{PROG}: the walker FELL (see the sim log)")
            self.say(
                f"{PROG}: the run LOST DATA: messages never reached the recorder "
                f"(walker_bag info lists the gaps); logs {self.logs}"
            )
            return exit_codes.DATA_LOST
        if sim_status == exit_codes.OK:
            return exit_codes.OK
        if sim_status == exit_codes.FELL:
            self.say(f"{PROG}: the walker FELL (see the sim log)")
            return exit_codes.FELL
        self.say(f"{PROG}: sim_node failed (status {sim_status}); logs in {self.logs}")
        return exit_codes.CRASH

    def _print_recorder_summary(self) -> None:
        try:
            text = (self.logs / "recorder.log").read_text(errors="replace")
        except OSError:
            return
        for line in text.splitlines():
            if line.startswith(("recorder: wrote", "recorder: INCOMPLETE")):
                print(line, flush=True)

    def run(self) -> int:
        """Start, watch, finish: the run's status (``Interrupted`` passes through, after every
        process was stopped)."""
        try:
            self.start()
            try:
                sim_status = self.watch()
            except RunFailed as failed:
                self.stop_all()
                return failed.code
            return self.finish(sim_status)
        except Interrupted:
            self.say(f"{PROG}: interrupted, stopping the nodes")
            self.stop_all()
            raise


class RunFailed(Exception):
    def __init__(self, code: int) -> None:
        super().__init__(code)
        self.code = code


# -- the domain --------------------------------------------------------------------------------


def _domain_in_use(domain: int) -> str | None:
    """The nodes found in ``domain`` (a participant that took no lock), or None: in a child
    process, so that the launcher itself never joins a domain."""
    res = subprocess.run(
        [sys.executable, "-m", "walker_ros.cli.run_domain", "--in-use", str(domain)],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    if res.returncode != 0:
        return None
    return res.stdout.strip() or "nodes found"


def claim_domain(
    pid: int, in_use: Callable[[int], str | None] = _domain_in_use
) -> tuple[int, IO[str]]:
    """The first free domain of ``run_domain.CANDIDATES`` from one that depends on ``pid``,
    with its lock file held open (the caller passes its descriptor to every node)."""
    cands = run_domain.CANDIDATES
    for k in range(len(cands)):
        domain = cands[(pid + k) % len(cands)]
        f = run_domain.lock_path(domain).open("a")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        seen = in_use(domain)
        if seen is None:
            return domain, f
        print(f"{PROG}: domain {domain} is not locked but in use ({seen}); trying another",
              file=sys.stderr)  # fmt: skip
        f.close()
    raise Refused(
        "no free ROS domain in 1-100 (every one is held by a run or a test session); name one "
        "with --domain N"
    )


# -- directories -----------------------------------------------------------------------------


def claim_directories(bag: Path) -> tuple[Path, list[Path]]:
    """Create DIR and DIR.logs (and DIR's missing parents); refuse, creating nothing, if either
    exists or cannot be made. Returns the logs directory and every directory created."""
    logs = bag.parent / (bag.name + ".logs")
    made: list[Path] = []
    missing = []
    p = bag.parent
    while not p.exists():
        missing.append(p)
        p = p.parent
    try:
        for d in reversed(missing):
            d.mkdir()
            made.append(d)
        try:
            bag.mkdir()
        except FileExistsError:
            raise Refused(f"bag directory {bag} already exists; choose a new --bag") from None
        made.append(bag)
        try:
            logs.mkdir()
        except FileExistsError:
            raise Refused(f"logs directory {logs} already exists; choose a new --bag") from None
        made.append(logs)
    except OSError as exc:
        remove_directories(made)
        where = exc.filename or bag
        raise Refused(
            f"cannot create {where}: {exc.strerror or exc}; choose a --bag in a directory you "
            "can write"
        ) from None
    except Refused:
        remove_directories(made)
        raise
    return logs, made


def remove_directories(made: list[Path]) -> None:
    """Undo ``claim_directories`` for a run refused before it started (what it wrote inside
    them first: only the overlay and the domain file)."""
    for d in reversed(made):
        for name in ("scenario_params.yaml", run_domain.DOMAIN_FILE):
            try:
                (d / name).unlink()
            except OSError:
                pass
        try:
            d.rmdir()
        except OSError:
            pass


# -- the command -----------------------------------------------------------------------------


def build_parser() -> ArgumentParser:
    """The command line of walker_stack (also read by walker_docs)."""
    from walker_ros.core.sim.scenario import MAX_STEPS

    p = ArgumentParser(
        prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--scenario", required=True, help="scenario YAML (config/scenarios/)")
    p.add_argument("--bag", required=True, help="bag directory to create (must not exist)")
    p.add_argument("--steps", type=int_in(1, MAX_STEPS), help="steps (default: the scenario's)")
    p.add_argument("--mode", choices=("lockstep", "realtime"), help="default: lockstep")
    p.add_argument(
        "--lambda",
        dest="lambda_",
        type=lambda_in_range(),
        help="the DCLF rate (default: the scenario's)",
    )
    p.add_argument(
        "--domain",
        type=int_in(0, run_domain.MAX_DOMAIN),
        help="the ROS domain to walk in (default: a free one of its own)",
    )
    p.add_argument(
        "--composed",
        action="store_true",
        help="the control loop's nodes in one process (walker_container)",
    )
    p.add_argument(
        "--print-commands",
        action="store_true",
        help="print each process's command line (and write the overlay); start nothing",
    )
    return p


def _config_dir() -> Path:
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_prefix
    except ImportError:
        raise Refused(
            "ament_index_python is missing; run 'make setup' and 'source scripts/env.sh'"
        ) from None
    try:
        prefix = Path(get_package_prefix("walker_ros"))
    except PackageNotFoundError:
        raise Refused(
            "walker_ros is not installed; run 'make setup' (or colcon build) and 'source "
            "scripts/env.sh' first"
        ) from None
    return prefix / "share" / "walker_ros" / "config"


def _restart_limit() -> int:
    text = os.environ.get(RESTARTS_ENV, str(DEFAULT_RESTARTS)).strip()
    if not text.isdigit() or len(text) > 6:
        raise Refused(f"{RESTARTS_ENV} must be a whole number (0-999999), not {text[:20]!r}")
    return int(text)


def _extra_params() -> str | None:
    extra = os.environ.get(EXTRA_PARAMS_ENV, "")
    if not extra:
        return None
    if not Path(extra).is_file():
        raise Refused(f"{EXTRA_PARAMS_ENV}={extra}: no such file")
    return str(Path(extra).resolve())


def _which_ros2() -> None:
    from shutil import which

    if which("ros2") is None:
        raise Refused("no 'ros2' command; run 'make setup' and 'source scripts/env.sh'")


def _install_signal_handlers() -> None:
    def handler(signum: int, frame: object) -> None:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # once: a second Ctrl-C does not restart
        signal.signal(signal.SIGTERM, signal.SIG_IGN)  # the stop
        raise Interrupted

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from walker_ros.cli.stack_params import overlay as make_overlay
    from walker_ros.core.sim.scenario import ScenarioError

    bag = Path(args.bag.rstrip("/") or "/")
    made: list[Path] = []
    lock: IO[str] | None = None
    try:
        # everything that can refuse the run, before anything is created
        _which_ros2()
        config = _config_dir()
        restart_limit = _restart_limit()
        extra = _extra_params()
        try:
            params, control = make_overlay(
                Path(args.scenario), str(bag), args.steps, args.mode, args.lambda_
            )
        except (ScenarioError, OSError) as exc:
            raise Refused(str(exc)) from None
        env = dict(os.environ, PYTHONUNBUFFERED="1", **{LAUNCHER_PID_ENV: str(os.getpid())})
        how = ""
        if not args.print_commands:
            if args.domain is not None:
                env["ROS_DOMAIN_ID"], how = str(args.domain), "named by --domain"
            elif os.environ.get("ROS_DOMAIN_ID", "") not in (
                "",
                os.environ.get("WALKER_ROS_DEFAULT_DOMAIN", ""),
            ):
                how = "ROS_DOMAIN_ID from your environment"
            else:
                try:
                    domain, lock = claim_domain(os.getpid())
                except OSError as exc:  # no writable temporary directory for the locks
                    raise Refused(
                        f"cannot take a ROS domain's lock ({exc.strerror or exc}); set TMPDIR to "
                        "a directory you can write, or name a domain with --domain N"
                    ) from None
                env["ROS_DOMAIN_ID"], how = str(domain), "a free one of its own"
            logs, made = claim_directories(bag)
        else:
            logs = bag.parent / (bag.name + ".logs")
            if not logs.is_dir():
                logs.mkdir(parents=True)
        overlay_path = logs / "scenario_params.yaml"
        try:
            overlay_path.write_text(dump_params(params))
            if not args.print_commands:
                (logs / run_domain.DOMAIN_FILE).write_text(env["ROS_DOMAIN_ID"] + "\n")
        except OSError as exc:
            raise Refused(f"cannot write {overlay_path}: {exc.strerror or exc}") from None
    except Refused as exc:
        remove_directories(made)
        print(f"{PROG}: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT

    specs = node_commands(control, args.composed, config, overlay_path, extra)
    if args.print_commands:
        for spec in specs:
            print(f"{spec.name}: {' '.join(spec.command)}")
        return exit_codes.OK
    domain_id = env["ROS_DOMAIN_ID"]
    print(
        f"{PROG}: ROS domain {domain_id} ({how}); join it with 'walker_push --run {bag}' or "
        f"ROS_DOMAIN_ID={domain_id}",
        flush=True,
    )
    keep = (lock.fileno(),) if lock is not None else ()
    run = StackRun(specs, process_spawner(logs, env, keep), logs, restart_limit)
    _install_signal_handlers()
    try:
        code = run.run()
    except Interrupted:
        return INTERRUPTED
    finally:
        for copier in _COPIERS:  # the sim's last lines, before the launcher's own
            copier.join(5.0)
    if code == exit_codes.OK:
        print(f"{PROG}: done; bag {bag}, logs {logs}", flush=True)
    elif code == exit_codes.FELL:
        print(f"{PROG}: bag {bag}", file=sys.stderr, flush=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
