"""Faults, bad input, falls and crash-safe bags in the running stack, with nothing lost."""

from __future__ import annotations

import csv
import os
import signal
import subprocess

import pytest
from conftest import PYTHON, ROOT
from stack_helpers import (
    descendants,
    diagnostics_values,
    make_overlay,
    metadata_counts,
    node_cmd,
    poll_until,
    read_topics,
    read_topics_tolerant,
    run_stack,
    run_walker_sim,
    running,
    start_stack,
    tick_stamps_s,
    ticks_missing,
    write_scenario,
)

from walker_ros.core.sim.protocol_params import ProtocolParams
from walker_ros.ros.node_base import BLOCKED_KEY, BLOCKED_TOTAL_KEY

RECORDER_TIMEOUT_S = ProtocolParams.recorder_timeout_s
WALK = "name: walk\nsteps: {steps}\nlambda: 0.5\nslope: 0.009\nreference: fixed\ncontrol: dclf\n"


def walker_sim_rows(tmp_path, scenario, steps=None):
    return run_walker_sim(tmp_path / "sim", scenario, steps)


def _passive_recording(tmp_path, launch, name="walk"):
    scn = write_scenario(
        tmp_path / f"{name}.yaml", "name: p\nsteps: 400\nslope: 0.009\ncontrol: passive\n"
    )
    bag = tmp_path / "bag"
    overlay = make_overlay(tmp_path, scn, bag)
    rec = launch("recorder", node_cmd("recorder", overlay))
    sim = launch("sim", node_cmd("sim", overlay, "wait_for_nodes:=['recorder']"))
    return bag, rec, sim


def _wait_sim_state(ros_graph, diags, pred, timeout, what):
    def ok():
        vals = [v for v in diagnostics_values(diags, "/walker/sim")]
        return bool(vals) and pred(vals[-1])

    ros_graph.spin_until(ok, timeout, what)


def _digests(directory) -> dict[str, str]:
    import hashlib

    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(directory.iterdir())
        if p.is_file()
    }


def _walker_bag(*args) -> subprocess.CompletedProcess:
    return subprocess.run(
        [PYTHON, "-m", "walker_ros.cli.bag", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )


def _rss_kib(pid: int) -> int:
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


LOAD_MINUTES = float(os.environ.get("WALKER_LOAD_SIM_MINUTES", "1"))


def _passive_1khz(tmp_path, name: str, steps: int, launch, ros_graph, extra: str = ""):
    """A passive walk at 1 kHz with the nodes it needs (recorder, estimator, supervisor, sim) and
    every /diagnostics message collected: (bag, diagnostics list, processes by node). ``extra``:
    more parameter lines (YAML, indented for ``ros__parameters``) for every node."""
    from diagnostic_msgs.msg import DiagnosticArray

    from walker_ros.ros import qos

    scn = write_scenario(
        tmp_path / f"{name}.yaml", f"name: {name}\nsteps: {steps}\nslope: 0.009\ncontrol: passive\n"
    )
    bag = tmp_path / "bag"
    overlay = make_overlay(tmp_path, scn, bag)
    (tmp_path / "rate.yaml").write_text(
        "/**:\n  ros__parameters:\n    control_rate_hz: 1000.0\n" + extra
    )
    diags: list = []
    ros_graph.node.create_subscription(
        DiagnosticArray, "/diagnostics", diags.append, qos.DIAGNOSTICS
    )
    procs = {
        n: launch(n, [*node_cmd(n, overlay), "--params-file", str(tmp_path / "rate.yaml")])
        for n in ("recorder", "slope_estimator", "gait_supervisor", "sim")
    }
    return bag, diags, procs


def _published(output: str) -> dict[str, int]:
    """What a node says it published (the line it prints at exit): topic -> count."""
    sent: dict[str, int] = {}
    for line in output.splitlines():
        if ": published " in line:
            for item in line.split(": published ", 1)[1].split(", "):
                topic, count = item.rsplit(" ", 1)
                sent[topic] = int(count)
    return sent


def test_bad_messages_are_rejected_counted_and_change_nothing(tmp_path, ros_graph, monkeypatch):
    """The handlers' own checks: every bad value is rejected and counted and changes nothing. The
    test's node publishes on the stack's topics all run long, so the owner checks are off here
    (a stranger's topics are refused whole with them on: test_inproc_stack.py)."""
    import math

    from sensor_msgs.msg import JointState
    from walker_msgs.msg import Disturbance, HipTorque, MidStance, StepCommand

    from walker_ros.ros import qos

    scn = write_scenario(tmp_path / "walk.yaml", WALK.format(steps=12))
    seen: list[int] = []
    node = ros_graph.node
    node.create_subscription(
        MidStance, "/walker/mid_stance", lambda m: seen.append(m.step), qos.EVENTS
    )
    pubs = {
        "dist": node.create_publisher(Disturbance, "/walker/disturbance", qos.DISTURBANCE),
        "cmd": node.create_publisher(StepCommand, "/walker/step_command", qos.EVENTS),
        "js": node.create_publisher(JointState, "/walker/joint_states", qos.CONTROL),
        "mid": node.create_publisher(MidStance, "/walker/mid_stance", qos.EVENTS),
        "tau": node.create_publisher(HipTorque, "/walker/hip_torque", qos.CONTROL),
    }
    monkeypatch.setenv("WALKER_ROS_OWNER_CHECKS", "off")
    proc = start_stack(tmp_path / "bag", scn)
    try:
        ros_graph.spin_until(lambda: seen and max(seen) >= 2, 120, "the stack walking")
        ros_graph.spin_until(
            lambda: all(p.get_subscription_count() > 0 for p in pubs.values()), 30, "matching"
        )
        k = max(seen)
        for impulse in (math.nan, math.inf, -math.inf, 1e3):
            pubs["dist"].publish(Disturbance(impulse=impulse, at_step=True, step=k + 3))
        pubs["dist"].publish(Disturbance(impulse=0.01, at_step=True, step=0))  # already passed
        pubs["cmd"].publish(StepCommand(step=k, phi_strike=-3.0, push_off=0.0))
        pubs["cmd"].publish(StepCommand(step=k, phi_strike=-0.3, push_off=math.nan))
        pubs["js"].publish(
            JointState(name=["stance_leg", "hip"], position=[0.1], velocity=[0.0, 0.0])
        )
        pubs["js"].publish(JointState(name=["a", "b"], position=[0.1, 0.2], velocity=[0.0, 0.0]))
        for garbage in (b"\x00\x01\x00\x00\xde\xad", b"\x00\x01\x00\x00" + b"\xff" * 7, b""):
            pubs["mid"].publish(garbage)
            pubs["tau"].publish(garbage)
        out, _ = proc.communicate(timeout=240)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out
    msgs = read_topics_tolerant(tmp_path / "bag")
    assert msgs["undecodable"]  # the garbage was recorded as it was sent
    mids = msgs["/walker/mid_stance"]
    rows = walker_sim_rows(tmp_path, scn)
    assert [m.theta_dot_true for m in mids] == [float(r["theta_dot_mid"]) for r in rows]
    assert all(m.impulse_applied == 0.0 for m in mids)
    diag = msgs["/diagnostics"]
    sim = diagnostics_values(diag, "/walker/sim")[-1]
    assert int(sim["rejected disturbance"]) == 5
    assert int(sim["rejected step_command"]) == 2
    assert int(sim["rejected hip_torque"]) >= 2
    swing = diagnostics_values(diag, "/walker/swing_controller")[-1]
    assert int(swing["rejected joint_states"]) == 2
    assert int(swing["rejected step_command"]) == 2
    assert int(swing["rejected mid_stance"]) >= 2
    for name in ("gait_supervisor", "dclf_controller"):
        assert int(diagnostics_values(diag, f"/walker/{name}")[-1]["rejected mid_stance"]) >= 2
    logs = (tmp_path / "bag.logs" / "sim.log").read_text()
    assert "rejected a message on" in logs  # throttled: one line per 2 s per call site


def test_a_fall_is_published_the_launcher_fails_and_the_analysis_marks_it(tmp_path):
    scn = write_scenario(
        tmp_path / "fall.yaml",
        "name: fall\nsteps: 8\nlambda: 0.5\nslope: 0.009\nreference: fixed\ncontrol: dclf\n"
        "disturbances: [{step: 2, impulse: -0.5}]\n",
    )
    res = run_stack(tmp_path / "bag", scn)
    assert res.returncode == 3, res.stdout + res.stderr
    assert "FELL" in res.stderr
    falls = read_topics(tmp_path / "bag")["/walker/fall"]
    assert len(falls) == 1 and falls[0].reason == "fell_backward" and falls[0].step == 2
    out = tmp_path / "analysis"
    subprocess.run(
        [
            PYTHON,
            "-m",
            "walker_ros.cli.analyze",
            str(tmp_path / "bag"),
            "--out",
            str(out),
            "--no-gif",
            "--quiet",
        ],
        check=True,
        cwd=ROOT,
        timeout=300,
    )
    rows = list(csv.DictReader((out / "steps.csv").open()))
    assert [r["fell"] for r in rows].count("True") == 1
    assert "fell" in (out / "report.md").read_text().lower()


def test_reset_on_fall_walks_on(tmp_path):
    scn = write_scenario(
        tmp_path / "fall.yaml",
        "name: fall\nsteps: 7\nlambda: 0.5\nslope: 0.009\nreference: fixed\ncontrol: dclf\n"
        "disturbances: [{step: 2, impulse: -0.5}]\n",
    )
    overlay_extra = tmp_path / "reset.yaml"
    overlay_extra.write_text("/**/sim:\n  ros__parameters:\n    on_fall: reset\n")
    env = dict(os.environ, WALKER_STACK_EXTRA_PARAMS=str(overlay_extra))
    res = subprocess.run(
        [
            str(ROOT / "scripts" / "walker_stack.sh"),
            "--scenario",
            str(scn),
            "--bag",
            str(tmp_path / "bag"),
        ],
        capture_output=True,
        text=True,
        timeout=240,
        env=env,
        cwd=ROOT,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    msgs = read_topics(tmp_path / "bag")
    assert len(msgs["/walker/fall"]) == 1
    assert [m.step for m in msgs["/walker/mid_stance"]] == [0, 1, 3, 4, 5, 6, 7]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_recorder_stopped_by_a_signal_writes_a_complete_bag(tmp_path, launch, ros_graph, sig):
    from rosgraph_msgs.msg import Clock

    from walker_ros.bag.reader import ScanResult, scan
    from walker_ros.ros import qos

    clocks: list = []
    ros_graph.node.create_subscription(Clock, "/clock", clocks.append, qos.CLOCK)
    bag, rec, sim = _passive_recording(tmp_path, launch)
    ros_graph.spin_until(lambda: len(clocks) > 2000, 120, "the sim running")
    sim.stop()
    rec.proc.send_signal(sig)
    assert rec.proc.wait(30) == 0, rec.output()
    res = ScanResult()
    n = sum(1 for _ in scan(bag, res))
    assert res.complete and (bag / "metadata.yaml").exists()
    got = read_topics(bag)
    assert sum(len(v) for v in got.values()) == n
    assert len(got["/clock"]) >= len(clocks) - 5  # everything the probe saw (it started later)


def test_recorder_killed_leaves_a_bag_that_repair_makes_readable(tmp_path, launch, ros_graph):
    from rosgraph_msgs.msg import Clock

    from walker_ros.ros import qos

    last: list = []
    ros_graph.node.create_subscription(Clock, "/clock", lambda m: last.append(m), qos.CLOCK)
    bag, rec, sim = _passive_recording(tmp_path, launch)
    ros_graph.spin_until(lambda: len(last) > 3000, 120, "the sim running")
    os.kill(rec.pid, signal.SIGKILL)
    rec.proc.wait(10)
    at_kill = last[-1].clock.sec + last[-1].clock.nanosec * 1e-9
    sim.stop()
    assert not (bag / "metadata.yaml").exists()
    before = _digests(bag)
    res = subprocess.run(
        [PYTHON, "-m", "walker_ros.cli.bag", "repair", str(bag)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    assert _digests(bag) == before  # the recorded file is never changed: a new bag is written
    got = read_topics(bag.with_name("bag.repaired"))
    clocks = got["/clock"]
    t_last = clocks[-1].clock.sec + clocks[-1].clock.nanosec * 1e-9
    assert at_kill - t_last <= 1.0 + 0.2, (at_kill, t_last)  # at most ~1 s of sim lost
    ticks = [round((c.clock.sec + c.clock.nanosec * 1e-9) * 200) for c in clocks]
    assert ticks == list(range(ticks[0], ticks[0] + len(ticks)))  # no gap before the cut


def test_killed_controllers_fall_back_and_resume_when_restarted(tmp_path, launch, ros_graph):
    from diagnostic_msgs.msg import DiagnosticArray

    from walker_ros.ros import qos

    scn = write_scenario(tmp_path / "walk.yaml", WALK.format(steps=70))
    bag = tmp_path / "bag"
    overlay = make_overlay(tmp_path, scn, bag)
    diags: list = []
    ros_graph.node.create_subscription(
        DiagnosticArray, "/diagnostics", diags.append, qos.DIAGNOSTICS
    )
    procs = {
        n: launch(n, node_cmd(n, overlay))
        for n in (
            "recorder",
            "slope_estimator",
            "gait_supervisor",
            "dclf_controller",
            "swing_controller",
        )
    }
    sim = launch("sim", node_cmd("sim", overlay, "command_timeout_s:=1.0"))
    _wait_sim_state(ros_graph, diags, lambda v: int(v["step"]) >= 2, 120, "walking")
    for victim in ("swing_controller", "dclf_controller", "slope_estimator", "gait_supervisor"):
        os.kill(procs[victim].pid, signal.SIGKILL)
        procs[victim].proc.wait(10)
        _wait_sim_state(
            ros_graph,
            diags,
            lambda v: v["fallback active for"] != "none",
            60,
            f"the fallback after killing {victim}",
        )
        procs[victim] = launch(f"{victim}_restarted", node_cmd(victim, overlay))
        _wait_sim_state(
            ros_graph,
            diags,
            lambda v: v["fallback active for"] == "none",
            90,
            f"normal control after restarting {victim}",
        )
    assert sim.proc.wait(300) == 0, sim.output()
    for p in procs.values():
        p.stop()
    msgs = read_topics(bag)
    steps = [m.step for m in msgs["/walker/mid_stance"]]
    assert steps == list(range(71))
    warn = [
        s
        for arr in msgs["/diagnostics"]
        for s in arr.status
        if s.name == "/walker/sim" and "fallback" in s.message
    ]
    assert len(warn) >= 4
    final = diagnostics_values(msgs["/diagnostics"], "/walker/sim")[-1]
    assert final["fallback active for"] == "none"
    assert int(final["torque timeouts"]) > 0 and int(final["command timeouts"]) > 0
    assert not msgs["/walker/fall"]


def test_nodes_end_with_a_killed_launcher_and_the_bag_is_closed(tmp_path, ros_graph):
    """Issue 17.3: kill -9 of the launcher left five nodes running and the bag open."""

    from walker_msgs.msg import MidStance

    from walker_ros.ros import qos

    seen: list[int] = []
    ros_graph.node.create_subscription(
        MidStance, "/walker/mid_stance", lambda m: seen.append(m.step), qos.EVENTS
    )
    scn = write_scenario(tmp_path / "walk.yaml", WALK.format(steps=400))
    proc = start_stack(tmp_path / "bag", scn)
    nodes: dict[int, str] = {}
    try:
        ros_graph.spin_until(lambda: seen and max(seen) >= 3, 120, "the stack walking")
        nodes = {p: c for p, c in descendants(proc.pid).items() if "/lib/walker_ros/" in c}
        assert len(nodes) == 6, "\n".join(nodes.values())
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
        poll_until(
            lambda: not any(running(p) for p in nodes),
            15.0,
            "every node to end after the launcher was killed",
            detail=lambda: f"still running: { {p: c for p, c in nodes.items() if running(p)} }",
            period_s=0.2,
        )
    finally:
        # the nodes too: once the launcher is killed they are no longer its descendants, and one
        # left running in the session's domain spoiled every later stack test of the session
        for p in {*descendants(proc.pid), *nodes}:
            if running(p):
                os.kill(p, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()
        proc.wait()
    info = _walker_bag("info", tmp_path / "bag")
    assert info.returncode == 0, info.stdout + info.stderr
    assert "complete, every CRC checks" in info.stdout
    log = (tmp_path / "bag.logs" / "recorder.log").read_text()
    assert "the launcher (pid" in log and "is gone" in log
    mids = read_topics(tmp_path / "bag")["/walker/mid_stance"]
    assert [m.step for m in mids] == list(range(len(mids))) and len(mids) >= 4


def _stop_the_recorder(tmp_path, seconds: float):
    """A passive 300-step run under the launcher whose recorder is SIGSTOPped for ``seconds``
    from step 15 (about 3,700 ticks): (launcher process, its output, the bag, ticks lost
    per topic by the gap records), after checking the gap records against the bag's own stamps
    and against what the simulator says it sent (every tick is in the bag or in a gap record).

    The stop is timed on the sim's own progress line in its log, not on a count of /clock: this
    process cannot keep up with the sim's 3,000 ticks/s, so under the full suite its 3,000th
    /clock came when the run was nearly over and the stop missed the run. The run walks in a
    domain nobody holds, the launcher's default: a shared-memory port keeps the health check of
    the process that created it, and in the session's domain the graph node of this session
    keeps open the ports of earlier tests' nodes, so the recorder got a port of 1 s there and was
    cut off after the stop (docs/reliability.md)."""
    import time

    from walker_ros.bag.gaps import gaps_in, summary
    from walker_ros.bag.reader import ScanResult, scan
    from walker_ros.cli.run_domain import claim_free_domain

    scn = write_scenario(
        tmp_path / "p.yaml", "name: p\nsteps: 300\nslope: 0.009\ncontrol: passive\n"
    )
    bag = tmp_path / "bag"
    sim_log_path = tmp_path / "bag.logs" / "sim.log"
    proc = start_stack(bag, scn, env_extra={"ROS_DOMAIN_ID": str(claim_free_domain(probe=True))})
    try:
        poll_until(
            lambda: sim_log_path.exists() and "step 15/300:" in sim_log_path.read_text(),
            120,
            "the run reaching step 15",
            [proc],
        )
        recs = [p for p, c in descendants(proc.pid).items() if "/recorder_node " in c]
        assert len(recs) == 1, recs
        os.kill(recs[0], signal.SIGSTOP)
        time.sleep(seconds)
        sim_log = (tmp_path / "bag.logs" / "sim.log").read_text()
        os.kill(recs[0], signal.SIGCONT)
        assert "finished (" not in sim_log, "the run ended while the recorder was stopped"
        out, _ = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    res = ScanResult()
    for _ in scan(bag, res):
        pass
    assert res.complete, out  # the file itself is whole; what is missing never reached it
    lost = summary(gaps_in(res.metadata))
    got = read_topics(bag)
    stamps = tick_stamps_s(got)
    clock_s, js_s = stamps["/clock"], stamps["/walker/joint_states"]
    assert lost.get("/clock", 0) == ticks_missing(clock_s, 200.0), out
    assert lost.get("/walker/joint_states", 0) == ticks_missing(js_s, 200.0), out
    sent = _published((tmp_path / "bag.logs" / "sim.log").read_text())
    # (the launcher's output with each: the shared-memory loss - after the stop nothing, not even
    # the run's end, reached the recorder - failed here without saying what the launcher said)
    assert sent["/clock"] == len(clock_s) + lost.get("/clock", 0), out
    assert sent["/walker/joint_states"] == len(js_s) + lost.get("/walker/joint_states", 0), out
    reports = diagnostics_values(got["/diagnostics"], "/walker/sim")
    sim = reports[-1]
    held_s = int(sim.get(BLOCKED_TOTAL_KEY, 0)) / 1000.0
    if "recorder stalls" not in sim and held_s > seconds - RECORDER_TIMEOUT_S:
        # The other outcome, and not the stack's: the recorder was stopped while it held the
        # lock of its shared-memory port, so the sim's publish calls to it were held inside Fast
        # DDS (in steps of whole seconds, seen 1-3 s) until the recorder went on (measured with a
        # bare rclpy pair, docs/reliability.md). Held that long, the sim was free for less than
        # recorder_timeout_s of the stop, so its timeout could not act; and it says so: the time
        # in blocked publish calls, and a warning naming each topic. (Twice in CI, once beside
        # CPU hogs and once in a fresh-clone run, ci77, this failed here before the sim measured
        # its publish calls: there 8.0 s held in four calls of 1-3 s.)
        assert "blocked for" in out and "inside the middleware" in out, out
        assert not lost, (lost, out)  # held, not walked on: nothing can be missing
        return proc, out, bag, lost
    assert "recorder stalls" in sim, f"no recorder stall: the sim's reports {reports}\n{out}"
    assert int(sim["recorder stalls"]) == 1, out  # the sim walked on once, and paced again:
    assert "the recorder makes progress again" in out
    return proc, out, bag, lost


def test_a_recorder_stopped_for_8_s_loses_nothing_or_the_launcher_says_so(tmp_path):
    """Issue 17.3: the recorder SIGSTOPped for 8 s in a passive 300-step run: the sim gave up
    pacing for the rest of the run, 1,112 joint states and 1,113 /clock were not in the bag, and
    the launcher exited 0."""
    from walker_ros import exit_codes

    proc, out, _bag, lost = _stop_the_recorder(tmp_path, 8.0)
    expected = exit_codes.DATA_LOST if lost else exit_codes.OK
    assert proc.returncode == expected, (lost, out)


def _kill_controllers_under_the_launcher(tmp_path, ros_graph, victims, env_extra=None):
    """A 40-step DCLF walk under the launcher; each of ``victims`` is killed with SIGKILL in
    turn, after the sim is back to normal control (a restarted node answers) or, if the run
    ends, not at all. Returns (launcher returncode, output, diagnostics seen)."""
    from diagnostic_msgs.msg import DiagnosticArray

    diags: list = []
    ros_graph.node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, qos_diag())
    scn = write_scenario(tmp_path / "walk.yaml", WALK.format(steps=40))
    env = dict(os.environ, **(env_extra or {}))
    proc = subprocess.Popen(
        [str(ROOT / "scripts" / "walker_stack.sh"), "--scenario", str(scn), "--bag",
         str(tmp_path / "bag")],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT, env=env,
    )  # fmt: skip
    try:
        _wait_sim_state(ros_graph, diags, lambda v: int(v["step"]) >= 2, 120, "walking")
        for victim in victims:
            pid = next(p for p, c in descendants(proc.pid).items() if f"/{victim}_node " in c)
            os.kill(pid, signal.SIGKILL)
            if env_extra:  # no restarts: the launcher stops the run
                break
            killed_at = int(diagnostics_values(diags, "/walker/sim")[-1]["step"])
            # restarted (a new process), and walking on under normal control two steps later;
            # a quick restart may answer before command_timeout_s, so no fallback is required
            ros_graph.spin_until(
                lambda victim=victim, pid=pid: any(
                    f"/{victim}_node " in c and p != pid for p, c in descendants(proc.pid).items()
                ),
                60,
                f"the launcher restarting {victim}",
            )

            def back(v, k=killed_at) -> bool:
                return v["fallback active for"] == "none" and int(v["step"]) >= k + 2

            try:
                _wait_sim_state(
                    ros_graph,
                    diags,
                    back,
                    90,
                    f"normal control after the launcher restarted {victim}",
                )
            except TimeoutError as e:  # once in seven CI runs: say what the nodes said
                last = diagnostics_values(diags, "/walker/sim")[-1:]
                tails = "".join(
                    f"\n----- {log.name} -----\n{log.read_text(errors='replace')[-3000:]}"
                    for log in sorted((tmp_path / "bag.logs").glob("*.log"))
                )
                raise TimeoutError(f"{e}; the sim's last diagnostics {last}{tails}") from None
        out, _ = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, out


def qos_diag():
    from walker_ros.ros import qos

    return qos.DIAGNOSTICS


def test_controllers_killed_under_the_launcher_are_restarted_and_control_resumes(
    tmp_path, ros_graph
):
    """Issue 17.3: kill -9 of a controller under the launcher aborted the run (status 1)."""
    code, out = _kill_controllers_under_the_launcher(
        tmp_path, ros_graph, ["dclf_controller", "swing_controller"]
    )
    assert code == 0, out
    for victim in ("dclf_controller", "swing_controller"):
        assert f"walker_stack: {victim} exited (status 137); restarting it (1 of 3)" in out
        log = (tmp_path / "bag.logs" / f"{victim}.log").read_text()
        assert log.count("]: ready") == 2, log  # the log of both runs is kept
        assert "--- restarted after status 137 ---" in log
    msgs = read_topics(tmp_path / "bag")
    assert [m.step for m in msgs["/walker/mid_stance"]] == list(range(41))
    assert not msgs["/walker/fall"]
    final = diagnostics_values(msgs["/diagnostics"], "/walker/sim")[-1]
    assert final["fallback active for"] == "none"


def test_a_controller_past_its_restart_limit_stops_the_run(tmp_path, ros_graph):
    code, out = _kill_controllers_under_the_launcher(
        tmp_path, ros_graph, ["dclf_controller"], {"WALKER_STACK_RESTARTS": "0"}
    )
    assert code == 1, out
    assert "dclf_controller exited early (status 137)" in out and "restarting" not in out


def test_realtime_under_cpu_load_reports_late_ticks_per_step_and_walks(tmp_path):
    """Issue 17.3: realtime under CPU load had 43 late ticks, reported only as a total, a strike
    far from its command and a fall with no push. Now the late ticks of every step are in the
    bag (MidStance.late_ticks) and steps.csv, and a late tick takes the plan's torque.

    What is asserted holds under any load (#20: this test used to depend on it): every late tick
    is in a step's count, in the bag and in the analysis alike, and every step whose ticks were
    all answered in time struck at its command. The loop runs composed with SCHED_FIFO
    (``realtime_priority``), as a realtime controller on a loaded machine should: the sim says
    so in its log, and then two CPU hogs cannot take its time slices."""
    import re

    scn = write_scenario(tmp_path / "walk.yaml", WALK.format(steps=8))
    prio = tmp_path / "prio.yaml"
    prio.write_text("/**/sim:\n  ros__parameters:\n    realtime_priority: 50\n")
    hogs = [
        subprocess.Popen([PYTHON, "-c", "while True: pass"]) for _ in range(2)
    ]  # two processes that spin, on the two cores
    try:
        env = dict(os.environ, WALKER_STACK_EXTRA_PARAMS=str(prio))
        res = run_stack(
            tmp_path / "bag", scn, extra=["--mode", "realtime", "--composed"], timeout=300, env=env
        )
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    assert res.returncode == 0, res.stdout + res.stderr
    assert "walking with SCHED_FIFO priority 50" in res.stdout + res.stderr
    mids = read_topics(tmp_path / "bag")["/walker/mid_stance"]
    assert [m.step for m in mids] == list(range(9))
    total = int(re.search(r"(\d+) late ticks", res.stdout).group(1))
    assert sum(m.late_ticks for m in mids) == total  # every late tick is in a step's count
    subprocess.run(
        [PYTHON, "-m", "walker_ros.cli.analyze", str(tmp_path / "bag"), "--out",
         str(tmp_path / "a"), "--no-gif", "--quiet"],
        check=True, cwd=ROOT, timeout=300,
    )  # fmt: skip
    rows = list(csv.DictReader((tmp_path / "a" / "steps.csv").open()))
    assert [int(r["late_ticks"]) for r in rows[:-1]] == [m.late_ticks for m in mids[1:]]
    assert all(r["fell"] == "False" for r in rows)
    on_time = [
        (float(r["phi_command"]), float(r["phi_strike"]))
        for r, m in zip(rows[:-1], mids[1:], strict=True)
        if m.late_ticks == 0
    ]
    assert all(abs(a - b) < 1e-3 for a, b in on_time), on_time


def test_every_parameter_has_a_description_and_a_range_or_choices():
    from walker_ros.ros.nodes.dclf_controller_node import DclfControllerNode
    from walker_ros.ros.nodes.gait_supervisor_node import GaitSupervisorNode
    from walker_ros.ros.nodes.recorder_node import RecorderNode
    from walker_ros.ros.nodes.sim_node import SimNode
    from walker_ros.ros.nodes.slope_estimator_node import SlopeEstimatorNode
    from walker_ros.ros.nodes.swing_controller_node import SwingControllerNode

    for cls in (
        SimNode,
        SlopeEstimatorNode,
        GaitSupervisorNode,
        DclfControllerNode,
        SwingControllerNode,
        RecorderNode,
    ):
        for spec in cls.PARAMS:
            assert len(spec.description) > 10, (cls.__name__, spec.name)
            if isinstance(spec.default, float) or (
                isinstance(spec.default, int) and not isinstance(spec.default, bool)
            ):
                assert spec.range is not None, (cls.__name__, spec.name)
            spec.check(spec.default)  # the default is allowed


@pytest.mark.parametrize(
    ("args", "expect"),
    [
        (["--params-file", "/nonexistent/params.yaml"], "params file"),
        (["--params-file", "{bad}"], "params file"),
        (["-p", "scenario:={scenario}"], "scenario key 'lambda'"),
        (["-p", "control_rate_hz:=nan"], "'control_rate_hz'"),
        (["-p", "steps:=-3"], "'steps'"),
        (["-p", "mode:=5"], "'mode'"),
        (["-p", "scenario:={bomb}"], "aliases are not allowed"),  # issue 17: an alias bomb
        (["-p", "steps:=100000000"], "'steps'"),
        (["-p", "disturbance_max_steps_ahead:=0"], "'disturbance_max_steps_ahead'"),
    ],
)
def test_bad_configuration_stops_the_sim_at_start(tmp_path, args, expect):
    from ament_index_python.packages import get_package_prefix

    bad = tmp_path / "bad.yaml"
    bad.write_text("/**:\n  ros__parameters: [this is: not: valid\n")
    scenario = tmp_path / "s.yaml"
    scenario.write_text("steps: 5\nlambda: 1.5\n")
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("a: &a [x, x, x]\nb: &b [*a, *a, *a]\nname: *b\nsteps: 5\n")
    args = [a.format(bad=bad, scenario=scenario, bomb=bomb) for a in args]
    exe = f"{get_package_prefix('walker_ros')}/lib/walker_ros/sim_node"
    res = subprocess.run([exe, "--ros-args", *args], capture_output=True, text=True, timeout=60)
    assert res.returncode == 2, res.stdout + res.stderr
    assert expect in res.stderr, res.stderr


def test_lockstep_result_is_identical_under_cpu_load(tmp_path):
    scn = write_scenario(
        tmp_path / "walk.yaml",
        WALK.format(steps=6).replace(
            "slope: 0.009", "slope: 0.009\ndisturbances: [{step: 1, impulse: 0.03}]"
        ),
    )
    hogs = [subprocess.Popen([PYTHON, "-c", "while True: pass"]) for _ in range(2)]
    try:
        res = run_stack(tmp_path / "bag", scn)
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    assert res.returncode == 0, res.stdout + res.stderr
    mids = read_topics(tmp_path / "bag")["/walker/mid_stance"]
    rows = walker_sim_rows(tmp_path, scn)
    assert [m.theta_dot_true for m in mids] == [float(r["theta_dot_mid"]) for r in rows]


def test_load_1khz_every_message_recorded_and_memory_flat(tmp_path, launch, ros_graph):
    """A passive walk with joint states at 1 kHz for WALKER_LOAD_SIM_MINUTES of sim time (1 in
    `make test`; `make load` runs the issue's 10): the bag holds every message each publisher
    says it sent, and no node's memory grows after the first third of the run."""
    step_s = 1.238  # one passive step at slope 0.009 in seconds (l = 1 m, g = 9.81)
    steps = max(3, round(LOAD_MINUTES * 60 / step_s))
    bag, diags, procs = _passive_1khz(tmp_path, "load", steps, launch, ros_graph)
    names = tuple(procs)
    rss: dict[str, list[int]] = {n: [] for n in names}

    def progress() -> int:
        vals = diagnostics_values(diags, "/walker/sim")
        return int(vals[-1]["step"]) if vals else -1

    for frac in (1 / 3, 2 / 3):
        ros_graph.spin_until(
            lambda f=frac: progress() >= f * steps,
            60 + 120 * LOAD_MINUTES * 60,
            f"{frac:.0%} of the run",
        )
        for n in names:
            rss[n].append(_rss_kib(procs[n].pid))
    assert procs["sim"].proc.wait(60 + 60 * LOAD_MINUTES * 10) == 0, procs["sim"].output()
    for n in names[1:3]:
        rss[n].append(_rss_kib(procs[n].pid))
    for n in names[1:3]:
        procs[n].stop()
    rss["recorder"].append(_rss_kib(procs["recorder"].pid))
    assert procs["recorder"].stop(60) == 0
    for n, values in rss.items():
        growth_mib = (max(values) - values[0]) / 1024
        assert growth_mib < 8, (n, values)
    counts = metadata_counts(bag)
    last: dict[str, int] = {}
    for n in names[1:]:  # each node prints what it published when it stops
        last.update(_published(procs[n].output()))
    assert last["/walker/joint_states"] >= LOAD_MINUTES * 60 * 1000 * 0.9
    for topic, sent in last.items():
        assert counts[topic] == sent, (topic, counts[topic], sent)


def test_a_stalled_recorder_pauses_the_simulation_and_nothing_is_lost(tmp_path, launch, ros_graph):
    """Lockstep pacing on the recorder: with the recorder stopped (SIGSTOP) the sim runs at most
    recorder_lag_ticks on and waits; once it continues, the walk finishes and the bag holds every
    joint state and /clock the sim sent."""
    import time

    # the sim walks on after max(recorder_timeout_s = 5 s, command_timeout_s) without the
    # recorder's progress; a paused sim reports on its 4 s heartbeat, so two reports took up to
    # 4-5 s each and the walk-on could come between them on a loaded machine (a CI failed so):
    # with command_timeout_s = 120 s the pause outlasts any wait below
    bag, diags, procs = _passive_1khz(
        tmp_path, "walk", 40, launch, ros_graph, extra="    command_timeout_s: 120.0\n"
    )
    _wait_sim_state(ros_graph, diags, lambda v: int(v["step"]) >= 2, 120, "walking")
    os.kill(procs["recorder"].pid, signal.SIGSTOP)
    try:
        time.sleep(0.5)  # the sim reaches the lag limit within a fraction of this

        def sim_reports() -> list[dict[str, str]]:
            return diagnostics_values(diags, "/walker/sim")

        n = len(sim_reports())

        def held() -> bool:  # the stop's other outcome: the recorder stopped with its
            # shared-memory port locked holds the sim's publish calls (docs/reliability.md)
            return any(BLOCKED_KEY in r for r in sim_reports()[n:])

        def paused() -> bool:  # two reports after the stop at one tick (a report sent before
            # the pause may still arrive after the sleep, so not simply the next two)
            since = sim_reports()[n:]
            return held() or (len(since) >= 2 and since[-1]["tick"] == since[-2]["tick"])

        ros_graph.spin_until(paused, 60, "two sim reports at one tick (the sim paused)")
        first, second = sim_reports()[-2:]
    finally:
        os.kill(procs["recorder"].pid, signal.SIGCONT)
    if not held():
        assert first["tick"] == second["tick"], (first, second)  # paused, not walking on
        assert int(second["waits for the recorder"]) >= 1
    assert int(second.get("recorder stalls", 0)) == 0, second  # paused, it did not walk on
    assert procs["sim"].proc.wait(300) == 0, procs["sim"].output()
    for name in ("slope_estimator", "gait_supervisor"):
        procs[name].stop()
    assert procs["recorder"].stop(60) == 0
    sent = _published(procs["sim"].output())
    counts = metadata_counts(bag)
    assert sent["/walker/joint_states"] > 40_000
    for topic in ("/walker/joint_states", "/clock", "/walker/markers"):
        assert counts[topic] == sent[topic], (topic, counts[topic], sent[topic])


def test_repair_refuses_a_bag_whose_recorder_is_running_and_the_recording_is_whole(
    tmp_path, launch, ros_graph
):
    """The issue: repair under a running recorder unlinked its file; the final bag held 46,104
    of 160,942 messages while info said complete. Now repair (and info) see the recorder's lock,
    refuse with status 6 and touch nothing; the bag ends whole, its counts those the sim sent."""
    from rosgraph_msgs.msg import Clock

    from walker_ros import exit_codes
    from walker_ros.ros import qos

    clocks: list = []
    ros_graph.node.create_subscription(Clock, "/clock", clocks.append, qos.CLOCK)
    bag, rec, sim = _passive_recording(tmp_path, launch)
    ros_graph.spin_until(lambda: len(clocks) > 2000, 120, "the sim running")
    rep = _walker_bag("repair", bag)
    assert rep.returncode == exit_codes.BAG_IN_USE, rep.stdout + rep.stderr
    assert "still recording" in rep.stderr and len(rep.stderr.strip().splitlines()) == 1
    assert not bag.with_name("bag.repaired").exists()
    assert _walker_bag("info", bag).returncode == exit_codes.BAG_IN_USE
    assert sim.proc.wait(300) == 0, sim.output()
    assert rec.stop(60) == 0
    info = _walker_bag("info", bag)
    assert info.returncode == exit_codes.OK, info.stdout
    sent = _published(sim.output())
    counts = metadata_counts(bag)
    got = read_topics(bag)
    for topic in ("/clock", "/walker/joint_states"):
        assert counts[topic] == sent[topic] == len(got[topic]), topic


def test_a_full_disk_stops_the_recorder_in_one_line_and_the_bag_repairs(
    tmp_path, launch, ros_graph
):
    """The recorder under a 2 MB file-size limit (RLIMIT_FSIZE: writes past it fail with EFBIG,
    as a full disk fails with ENOSPC): it used to die with a traceback. Now it stops writing, says
    so in one line, exits 7, and the file on disk is repaired with every /clock up to the cut."""
    from walker_ros import exit_codes

    scn = write_scenario(
        tmp_path / "p.yaml", "name: p\nsteps: 400\nslope: 0.009\ncontrol: passive\n"
    )
    bag = tmp_path / "bag"
    overlay = make_overlay(tmp_path, scn, bag)
    limited = ["bash", "-c", 'ulimit -f 2048 && exec "$@"', "bash", *node_cmd("recorder", overlay)]
    rec = launch("recorder", limited)
    sim = launch("sim", node_cmd("sim", overlay, "wait_for_nodes:=['recorder']"))
    assert rec.proc.wait(300) == exit_codes.DISK_FULL, rec.output()
    sim.stop()
    out = rec.output()
    assert "Traceback" not in out, out
    said = [line for line in out.splitlines() if "stopped recording" in line]
    assert len(said) == 1 and "File too large" in said[0] and "walker_bag repair" in said[0]
    assert not (bag / "metadata.yaml").exists()  # no claim beyond what reached the disk
    assert next(bag.glob("*.mcap")).stat().st_size <= 2048 * 1024
    info = _walker_bag("info", bag)
    assert info.returncode == exit_codes.DATA_DAMAGED and "cut short" in info.stdout
    rep = _walker_bag("repair", bag)
    assert rep.returncode == exit_codes.OK, rep.stdout + rep.stderr
    clocks = read_topics(bag.with_name("bag.repaired"))["/clock"]
    ticks = [round((c.clock.sec + c.clock.nanosec * 1e-9) * 200) for c in clocks]
    assert len(ticks) > 1000 and ticks == list(range(ticks[0], ticks[0] + len(ticks)))


def test_a_flood_of_disturbances_is_applied_or_rejected_counted_and_logged_throttled(
    tmp_path, launch, ros_graph
):
    """20,000 pushes sent before the walk: with a queue of 10 all but the last few were dropped
    unseen, and each accepted one logged a line. Now every one arrives and is counted: the 20,000
    small ones add up at their mid-stance, a push over the step's budget and one at step 2^32-1
    are rejected, and the sim logs a handful of lines."""
    import time

    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from walker_msgs.msg import Disturbance

    from walker_ros.ros import qos

    scn = write_scenario(tmp_path / "p.yaml", "name: p\nsteps: 8\nslope: 0.009\ncontrol: passive\n")
    bag = tmp_path / "bag"
    overlay = make_overlay(tmp_path, scn, bag)
    rec = launch("recorder", node_cmd("recorder", overlay))
    # The flood is sent while the sim waits for flood_done, and how long it takes depends on the
    # machine's load (63 s in one CI run): the start timeout is not what is tested here.
    sim = launch(
        "sim",
        node_cmd(
            "sim", overlay, "wait_for_nodes:=['recorder', 'flood_done']", "start_timeout_s:=3600.0"
        ),
    )
    node = ros_graph.node
    diags: list = []
    node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, qos.DIAGNOSTICS)
    pub = node.create_publisher(
        Disturbance,
        "/walker/disturbance",
        QoSProfile(
            history=HistoryPolicy.KEEP_ALL,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.VOLATILE,
        ),
    )

    def readers() -> set[str]:
        return {i.node_name for i in node.get_subscriptions_info_by_topic("/walker/disturbance")}

    ros_graph.spin_until(lambda: {"sim", "recorder"} <= readers(), 60, "sim and recorder")
    ros_graph.spin_until(lambda: pub.get_subscription_count() >= 2, 30, "matching")
    msgs = [Disturbance(impulse=1e-6, at_step=True, step=5) for _ in range(20_000)]
    msgs += [Disturbance(impulse=0.49, at_step=True, step=5)]  # over the step's budget
    msgs += [Disturbance(impulse=0.01, at_step=True, step=2**32 - 1)]  # never happens
    for m in msgs:
        while True:  # KEEP_ALL: publish fails while the readers lag; nothing is dropped
            try:
                pub.publish(m)
                break
            except Exception:
                time.sleep(0.01)
    assert pub.wait_for_all_acked(Duration(seconds=60))

    def taken() -> bool:  # the sim has taken every push from its queue
        vals = diagnostics_values(diags, "/walker/sim")
        return bool(vals) and (
            int(vals[-1].get("disturbances applied", 0))
            + int(vals[-1].get("rejected disturbance", 0))
            == len(msgs)
        )

    ros_graph.spin_until(taken, 120, "the sim taking every push")
    import rclpy

    done = rclpy.create_node("flood_done", context=ros_graph.context)  # now the sim walks
    try:
        assert sim.proc.wait(300) == 0, sim.output()
    finally:
        done.destroy_node()
    assert rec.stop(60) == 0
    got = read_topics(bag)
    total = 0.0
    for _ in range(20_000):
        total += 1e-6  # the sim adds them up in the order they came
    mid = {m.step: m for m in got["/walker/mid_stance"]}
    assert mid[5].impulse_applied == total
    assert all(m.impulse_applied == 0.0 for k, m in mid.items() if k != 5)
    status = diagnostics_values(got["/diagnostics"], "/walker/sim")[-1]
    assert int(status["disturbances applied"]) == 20_000
    assert int(status["rejected disturbance"]) == 2
    assert len(got["/walker/disturbance"]) == len(msgs)  # the recorder has every one too
    log = sim.output()
    lines = [x for x in log.splitlines() if "impulse" in x or "rejected a message" in x]
    assert 1 <= len(lines) < 100, lines  # one per 2 s per kind (it was one line per push)
