"""walker_stack (walker_ros/cli/stack.py) in process: start order, restarts, the ordered stop,
exit statuses, the domain claim and the refusals that leave nothing behind - with fake processes
and a fake clock, so that no test here starts a node."""

from __future__ import annotations

import fcntl
import signal
from pathlib import Path

import pytest

from walker_ros import exit_codes
from walker_ros.cli import run_domain, stack
from walker_ros.cli.stack import ProcessSpec, StackRun, node_commands
from walker_ros.cli.stack_params import STACK_NODES, nodes_for


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0
        self.hooks: list = []  # called at each sleep: the script of the fake processes

    def sleep(self, s: float) -> None:
        self.now += s
        for hook in list(self.hooks):
            hook(self.now)

    def monotonic(self) -> float:
        return self.now


class FakeProc:
    """A process that exits with ``status`` at fake time ``exit_at`` (None: runs until it gets a
    signal it obeys); SIGTERM ends it after ``term_delay`` s unless ``ignores_term``."""

    pids = iter(range(1000, 100000))

    def __init__(self, clock, log, name, exit_at=None, status=0, ignores_term=False, term_delay=0):
        self.pid = next(self.pids)
        self.name, self.log, self.clock = name, log, clock
        self.exit_at, self.status = exit_at, status
        self.ignores_term, self.term_delay = ignores_term, term_delay
        self.returncode: int | None = None
        self.signals: list[int] = []

    def poll(self):
        if self.returncode is None and self.exit_at is not None and self.clock.now >= self.exit_at:
            self.returncode = self.status
            self.log.append(("exit", self.name, self.status))
        return self.returncode

    def send_signal(self, sig):
        self.signals.append(sig)
        self.log.append(("signal", self.name, sig))
        if self.returncode is not None:
            return
        if sig == signal.SIGKILL:
            self.exit_at, self.status = self.clock.now, -9
        elif sig == signal.SIGTERM and not self.ignores_term:
            self.exit_at, self.status = self.clock.now + self.term_delay, 0


def _specs(control="dclf", composed=False):
    return node_commands(control, composed, Path("/cfg"), Path("/logs/overlay.yaml"), None)


def _run(tmp_path, behaviour, restart_limit=3, specs=None):
    """A StackRun whose process ``name`` behaves as ``behaviour[name]`` (FakeProc kwargs; a list
    gives one per start), and the log of what happened."""
    clock, log = FakeClock(), []
    starts: dict[str, int] = {}
    procs: dict[str, list[FakeProc]] = {}

    def spawn(spec: ProcessSpec, restarted_after):
        k = starts.get(spec.name, 0)
        starts[spec.name] = k + 1
        b = behaviour.get(spec.name, {})
        kw = b[min(k, len(b) - 1)] if isinstance(b, list) else b
        log.append(("start", spec.name, restarted_after))
        p = FakeProc(clock, log, spec.name, **kw)
        procs.setdefault(spec.name, []).append(p)
        return p

    said: list[str] = []
    run = StackRun(
        specs or _specs(), spawn, tmp_path, restart_limit, said.append, clock.sleep,
        clock.monotonic,
    )  # fmt: skip
    return run, log, said, procs


ENDS_WITH_RUN = {"exit_at": 5.2, "status": 0}  # every node ends itself on /walker/run_end


def _all_end_with_the_run(sim_status=0, **over):
    b = {s.name: dict(ENDS_WITH_RUN) for s in _specs()}
    b["sim"] = {"exit_at": 5.0, "status": sim_status}
    b.update(over)
    return b


def test_the_processes_start_in_the_tables_order_and_a_clean_run_is_status_0(tmp_path):
    run, log, said, _ = _run(tmp_path, _all_end_with_the_run())
    assert run.run() == exit_codes.OK
    assert [e[1] for e in log if e[0] == "start"] == [n.name for n in STACK_NODES]
    assert not [e for e in log if e[0] == "signal"]  # every node ended by itself
    assert not said


def test_a_fall_is_status_3_and_a_sim_crash_status_1(tmp_path):
    run, _, said, _ = _run(tmp_path, _all_end_with_the_run(sim_status=exit_codes.FELL))
    assert run.run() == exit_codes.FELL and any("FELL" in s for s in said)
    run, _, said, _ = _run(tmp_path, _all_end_with_the_run(sim_status=1))
    assert run.run() == exit_codes.CRASH and any("sim_node failed" in s for s in said)


def test_a_recorder_that_did_not_end_with_the_run_means_lost_data(tmp_path):
    """The sim ended the run, the recorder never saw its end (it had to be stopped): status 9,
    the walk may lack its last messages."""
    run, log, said, _ = _run(tmp_path, _all_end_with_the_run(recorder={}))
    assert run.run() == exit_codes.DATA_LOST
    assert ("signal", "recorder", signal.SIGTERM) in log
    assert any("never received the end of the run" in s for s in said)
    assert any("LOST DATA" in s for s in said)


def test_a_recorder_that_recorded_gaps_gives_status_9_also_after_a_fall(tmp_path):
    b = _all_end_with_the_run(sim_status=exit_codes.FELL)
    b["recorder"] = {"exit_at": 5.2, "status": exit_codes.DATA_LOST}
    run, _, said, _ = _run(tmp_path, b)
    assert run.run() == exit_codes.DATA_LOST
    assert any("FELL" in s for s in said) and any("LOST DATA" in s for s in said)


def test_the_stop_is_ordered_the_recorder_last_and_a_hung_node_killed(tmp_path):
    b = _all_end_with_the_run()
    for name in ("recorder", "dclf_controller"):
        b[name] = {}  # they do not end with the run
    b["swing_controller"] = {"ignores_term": True}
    run, log, said, _ = _run(tmp_path, b)
    run.run()
    sig = [(e[1], e[2]) for e in log if e[0] == "signal"]
    term_recorder = sig.index(("recorder", signal.SIGTERM))
    assert sig.index(("dclf_controller", signal.SIGTERM)) < term_recorder
    assert sig.index(("swing_controller", signal.SIGKILL)) < term_recorder
    assert any("swing_controller did not stop on SIGTERM" in s for s in said)
    # everyone's exit was seen before the recorder was asked to stop
    exits = [e[1] for e in log if e[0] == "exit"]
    assert exits[-1] == "recorder"


def test_a_dead_controller_is_restarted_up_to_the_limit_then_the_run_stops(tmp_path):
    b = _all_end_with_the_run()
    b["sim"] = {"exit_at": 100.0, "status": 0}
    b["swing_controller"] = [{"exit_at": 1.0, "status": -9}] * 2 + [dict(ENDS_WITH_RUN)]
    b["swing_controller"][-1]["exit_at"] = 100.2
    for name in b:
        if name not in ("sim", "swing_controller"):
            b[name] = {"exit_at": 100.2, "status": 0}
    run, log, said, _ = _run(tmp_path, b)
    assert run.run() == exit_codes.OK
    restarts = [e for e in log if e[0] == "start" and e[1] == "swing_controller"]
    assert [e[2] for e in restarts] == [None, 137, 137]  # the shell's 128 + 9
    assert sum("restarting it" in s for s in said) == 2

    b["swing_controller"] = {"exit_at": 1.0, "status": 1}  # dies at every start
    run, log, said, _ = _run(tmp_path, b, restart_limit=2)
    assert run.run() == exit_codes.CRASH
    assert sum(1 for e in log if e[0] == "start" and e[1] == "swing_controller") == 3
    assert any("exited early (status 1)" in s for s in said)
    assert ("signal", "sim", signal.SIGTERM) in log  # the others are stopped


@pytest.mark.parametrize(
    ("name", "status", "code"),
    [
        ("dclf_controller", exit_codes.BAD_INPUT, exit_codes.CRASH),  # refused: not restarted
        ("recorder", 1, exit_codes.CRASH),  # the recorder is never restarted
        ("recorder", exit_codes.DISK_FULL, exit_codes.DISK_FULL),  # the bag can be repaired
    ],
)
def test_a_node_that_cannot_be_restarted_ends_the_run(tmp_path, name, status, code):
    b = _all_end_with_the_run()
    b["sim"] = {"exit_at": 100.0}
    b[name] = {"exit_at": 1.0, "status": status}
    run, log, _, _ = _run(tmp_path, b)
    assert run.run() == code
    assert sum(1 for e in log if e[0] == "start" and e[1] == name) == 1


def test_a_composed_run_is_two_processes_and_its_container_is_not_restarted(tmp_path):
    specs = _specs(composed=True)
    assert [s.name for s in specs] == ["recorder", "sim"]
    assert specs[1].command[3] == "walker_container" and not specs[1].restartable
    assert specs[1].command[4:9] == [
        "sim", "slope_estimator", "gait_supervisor", "dclf_controller", "swing_controller"
    ]  # fmt: skip


def test_every_command_loads_the_shared_file_its_own_and_the_overlay_in_that_order():
    for spec, node in zip(_specs("passive"), nodes_for("passive"), strict=True):
        cmd = spec.command
        assert cmd[:4] == ["ros2", "run", "walker_ros", node.executable]
        files = [cmd[i + 1] for i, a in enumerate(cmd) if a == "--params-file"]
        assert files == ["/cfg/walker.yaml", f"/cfg/{node.params_file}", "/logs/overlay.yaml"]


def test_an_interrupt_stops_every_process_then_passes(tmp_path):
    b = {s.name: {} for s in _specs()}
    run, log, said, _ = _run(tmp_path, b)
    clock_hooks = run.sleep.__self__.hooks  # the fake clock

    def interrupt(now):
        if now > 1.0:
            clock_hooks.clear()
            raise stack.Interrupted

    clock_hooks.append(interrupt)
    with pytest.raises(stack.Interrupted):
        run.run()
    assert {e[1] for e in log if e[0] == "signal"} == {s.name for s in _specs()}
    assert all(p.poll() is not None for p in run.procs.values())
    assert any("interrupted" in s for s in said)


# -- refusals before anything starts ---------------------------------------------------------


def test_a_bag_that_exists_is_refused_and_nothing_is_created(tmp_path):
    (tmp_path / "bag").mkdir()
    with pytest.raises(stack.Refused, match="already exists"):
        stack.claim_directories(tmp_path / "bag")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bag"]
    (tmp_path / "x.logs").mkdir()
    with pytest.raises(stack.Refused, match="logs directory"):
        stack.claim_directories(tmp_path / "x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bag", "x.logs"]


def test_a_bag_in_a_directory_that_cannot_be_written_is_one_line_and_leaves_nothing(tmp_path):
    import os

    if os.geteuid() == 0:  # root writes anywhere: a file in the way stands for the read-only one
        (tmp_path / "file").write_text("")
        where = tmp_path / "file" / "a" / "bag"
    else:
        (tmp_path / "ro").mkdir(mode=0o500)
        where = tmp_path / "ro" / "a" / "bag"
    with pytest.raises(stack.Refused, match="cannot create"):
        stack.claim_directories(where)
    assert not (where.parent).exists()


def test_missing_parents_are_created_and_removed_again_on_a_refusal(tmp_path):
    logs, made = stack.claim_directories(tmp_path / "a" / "b" / "bag")
    assert logs == tmp_path / "a" / "b" / "bag.logs" and logs.is_dir()
    stack.remove_directories(made)
    assert list(tmp_path.iterdir()) == []


def test_main_refuses_a_bad_scenario_before_creating_anything(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(stack, "_which_ros2", lambda: None)
    monkeypatch.setattr(stack, "_config_dir", lambda: tmp_path / "cfg")
    scn = tmp_path / "s.yaml"
    scn.write_text("steps: -3\n")
    code = stack.main(["--scenario", str(scn), "--bag", str(tmp_path / "out" / "bag")])
    assert code == exit_codes.BAD_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "steps" in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.yaml"]


def test_main_refuses_a_bad_restart_limit_before_creating_anything(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(stack, "_which_ros2", lambda: None)
    monkeypatch.setattr(stack, "_config_dir", lambda: tmp_path / "cfg")
    monkeypatch.setenv(stack.RESTARTS_ENV, "three")
    code = stack.main(["--scenario", "x.yaml", "--bag", str(tmp_path / "bag")])
    assert code == exit_codes.BAD_INPUT and stack.RESTARTS_ENV in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_main_refuses_when_no_lock_for_a_domain_can_be_taken(tmp_path, monkeypatch, capsys):
    """TMPDIR gone or read-only: the issue's raw bash error and bag directories left behind."""
    monkeypatch.setattr(stack, "_which_ros2", lambda: None)
    monkeypatch.setattr(stack, "_config_dir", lambda: tmp_path / "cfg")
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    monkeypatch.setattr(run_domain, "lock_path", lambda d: tmp_path / "gone" / f"{d}.lock")
    scn = Path(__file__).parents[2] / "config" / "scenarios" / "paper_1_push.yaml"
    code = stack.main(["--scenario", str(scn), "--bag", str(tmp_path / "bag")])
    err = capsys.readouterr().err
    assert code == exit_codes.BAD_INPUT and "TMPDIR" in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_the_domain_claim_skips_domains_locked_or_in_use(tmp_path, monkeypatch):
    monkeypatch.setattr(run_domain, "lock_path", lambda d: tmp_path / f"{d}.lock")
    cands = run_domain.CANDIDATES
    held = open(tmp_path / f"{cands[0]}.lock", "a")
    fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
    probed = []

    def in_use(d):
        probed.append(d)
        return "/walker/sim" if d == cands[1] else None

    domain, lock = stack.claim_domain(0, in_use)
    assert domain == cands[2] and probed == [cands[1], cands[2]]
    with pytest.raises(OSError):  # held by this claim
        fcntl.flock(open(tmp_path / f"{cands[2]}.lock", "a"), fcntl.LOCK_EX | fcntl.LOCK_NB)
    lock.close()
    held.close()
