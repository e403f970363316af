"""The node stack in this test's process (the in-process tier, #20): the nodes composed on one
EventsExecutor with real DDS, against walker_sim, and the closed world as the graph-based owner
checks keep it - a stranger node's messages on a stack topic are refused while it is there, it is
reported, the run walks its fallbacks meanwhile and is back under control once it has gone."""

from __future__ import annotations

import pytest
from conftest import ROOT
from inproc_stack import InProcessStack
from stack_helpers import (
    assert_walked_its_own_run,
    diagnostics_values,
    read_topics,
    rejected_by,
    run_walker_sim,
    tick_stamps_s,
    ticks_missing,
)

PAPER = ROOT / "config" / "scenarios" / "paper_1_push.yaml"
BIG = 2**31


def test_the_stack_in_one_process_walks_exactly_what_walker_sim_walks(tmp_path):
    stack = InProcessStack(tmp_path, PAPER, steps=12)
    try:
        codes = stack.run(timeout=600)
    finally:
        stack.shutdown()
    assert set(codes.values()) == {0}, codes
    assert_walked_its_own_run(stack.bag, PAPER, 12, tmp_path)


def _forge(cls_name: str, **fields):
    import importlib

    m = getattr(importlib.import_module("walker_msgs.msg"), cls_name)()
    for k, v in fields.items():
        setattr(m, k, v)
    return m


class _Stranger:
    """A node of the test's beside the stack: from mid-stance ``start`` on it publishes
    ``sends`` [(topic, message)] once, and at mid-stance ``leave`` it destroys its publishers."""

    def __init__(self, stack: InProcessStack, sends, start: int, leave: int) -> None:
        import rclpy
        from walker_msgs.msg import MidStance

        from walker_ros.ros import qos

        self.node = rclpy.create_node("walker_test_stranger")
        self.sends, self.start, self.leave = sends, start, leave
        self.pubs: dict = {}
        self.sent = 0
        self.gone_at: int | None = None
        self.node.create_subscription(
            MidStance, f"/walker/{qos.MID_STANCE}", self.on_mid, qos.EVENTS_READER
        )

    def on_mid(self, m) -> None:
        from walker_ros.ros import qos

        if m.step >= self.start and not self.pubs and self.gone_at is None:
            for topic, msg in self.sends:
                if topic not in self.pubs:
                    profile = qos.CONTROL if topic == qos.HIP_TORQUE else qos.EVENTS
                    self.pubs[topic] = self.node.create_publisher(
                        type(msg), f"/walker/{topic}", profile
                    )
        elif self.pubs and self.sent == 0:
            for topic, msg in self.sends:
                self.pubs[topic].publish(msg)
                self.sent += 1
        if m.step >= self.leave and self.pubs:
            for pub in self.pubs.values():
                self.node.destroy_publisher(pub)
            self.pubs = {}
            self.gone_at = m.step


def _attacked_run(tmp_path, sends, start=2, leave=6, steps=16):
    stack = InProcessStack(tmp_path, PAPER, steps=steps)
    stranger = _Stranger(stack, sends, start, leave)
    codes = stack.run_with(stranger.node)
    assert set(codes.values()) == {0}, codes  # no fall, every node ended with the run
    assert stranger.sent == len(sends) and stranger.gone_at is not None
    return read_topics(stack.bag), stranger


def _assert_refused_reported_and_recovered(msgs, tmp_path, steps, node, topic, forged):
    mids = msgs["/walker/mid_stance"]
    assert [m.step for m in mids if not forged(m)] == list(range(steps + 1))
    assert rejected_by(msgs, node).get(topic, 0) >= 1
    last = diagnostics_values(msgs["/diagnostics"], f"/walker/{node}")[-1]
    assert int(last.get("strangers seen", 0)) >= 1, last
    # control is back once the stranger has gone: the last steps have no fallback active
    sim = diagnostics_values(msgs["/diagnostics"], "/walker/sim")
    assert sim[-1]["fallback active for"] == "none", sim[-1]
    # and the steps walked before the stranger came are walker_sim's
    rows = run_walker_sim(tmp_path / "ref", PAPER, steps)
    for m, row in list(zip(mids, rows, strict=False))[:2]:
        assert abs(m.theta_dot_true - float(row["theta_dot_mid"])) <= 1e-9, m.step


def test_a_strangers_foot_strike_is_refused_reported_and_the_run_recovers(tmp_path):
    from walker_ros.ros import qos

    forged = _forge("FootStrike", step=BIG - 1, phi_before=-0.2, stance_angle_to_gravity=0.1)
    msgs, _ = _attacked_run(tmp_path, [(qos.FOOT_STRIKE, forged)])
    assert all(e.step != BIG - 1 for e in msgs["/walker/slope_estimate"])
    _assert_refused_reported_and_recovered(
        msgs, tmp_path, 16, "slope_estimator", qos.FOOT_STRIKE, lambda m: False
    )


@pytest.mark.parametrize("phi", [-0.45])
def test_a_strangers_step_commands_never_steer_the_swing_or_the_simulator(tmp_path, phi):
    from walker_ros.ros import qos

    sends = [
        (qos.STEP_COMMAND, _forge("StepCommand", step=k, phi_strike=phi, theta_dot_mid=-0.06))
        for k in range(3, 8)
    ]
    msgs, _ = _attacked_run(tmp_path, sends)
    real = [c for c in msgs["/walker/step_command"] if c.phi_strike != phi]
    assert {c.step for c in real} <= set(range(17))
    # every strike happened at a real command's angle (or passively), never at the forged one
    assert all(abs(s.phi_before - phi) > 1e-3 for s in msgs["/walker/foot_strike"])
    _assert_refused_reported_and_recovered(
        msgs, tmp_path, 16, "swing_controller", qos.STEP_COMMAND, lambda m: False
    )
    assert rejected_by(msgs, "sim").get(qos.STEP_COMMAND, 0) >= 1


def test_far_ahead_mid_stances_from_a_stranger_stall_no_controller(tmp_path):
    from walker_ros.ros import qos

    sends = [
        (qos.MID_STANCE, _forge("MidStance", step=10**6 + i, theta_dot=-0.06)) for i in range(40)
    ]
    msgs, _ = _attacked_run(tmp_path, sends)
    for n in ("gait_supervisor", "dclf_controller", "swing_controller"):
        assert rejected_by(msgs, n).get(qos.MID_STANCE, 0) >= 1, n
    _assert_refused_reported_and_recovered(
        msgs, tmp_path, 16, "dclf_controller", qos.MID_STANCE, lambda m: m.step >= 10**6
    )


def test_a_strangers_clock_far_ahead_makes_no_gap_and_moves_no_clock(tmp_path):
    """#22: a /clock 1000 s ahead from a stranger was a 199,999-tick gap record and a run that
    'LOST DATA' (status 9)."""
    from rosgraph_msgs.msg import Clock

    from walker_ros.ros import qos

    ahead = Clock()
    ahead.clock.sec = 1000
    stack = InProcessStack(tmp_path, PAPER, steps=10)
    import rclpy

    node = rclpy.create_node("walker_test_clock_stranger")
    pub = node.create_publisher(Clock, qos.CLOCK_TOPIC, qos.CLOCK)
    sent = []

    def on_js(_data) -> None:
        if not sent and stack.nodes["sim"].proto.runner.next_tick > 200:
            pub.publish(ahead)
            sent.append(1)

    from sensor_msgs.msg import JointState

    node.create_subscription(JointState, "/walker/joint_states", on_js, qos.CONTROL, raw=True)
    codes = stack.run_with(node)
    assert sent and codes["recorder"] == 0, codes  # not 9: nothing was lost
    msgs = read_topics(stack.bag)
    assert rejected_by(msgs, "recorder").get("/clock", 0) >= 1
    stamps = [d.header.stamp.sec for d in msgs["/diagnostics"]]
    assert max(stamps) < 1000  # no node's clock jumped with the stranger's


def test_a_strangers_mid_stance_and_step_command_for_step_2_31_end_no_node(tmp_path):
    """Before (#17): the swing controller died on struct.error packing step 2^31."""
    from walker_ros.ros import qos

    sends = [
        (qos.MID_STANCE, _forge("MidStance", step=BIG, theta_dot=-0.06)),
        (qos.STEP_COMMAND, _forge("StepCommand", step=BIG, phi_strike=-0.3, theta_dot_mid=-0.06)),
    ]
    msgs, _ = _attacked_run(tmp_path, sends)
    got = rejected_by(msgs, "swing_controller")
    assert got.get(qos.MID_STANCE, 0) >= 1 and got.get(qos.STEP_COMMAND, 0) >= 1
    _assert_refused_reported_and_recovered(
        msgs, tmp_path, 16, "swing_controller", qos.MID_STANCE, lambda m: m.step == BIG
    )


def test_a_strangers_hip_torques_never_reach_the_simulator(tmp_path):
    """Full torques answered to every joint state by another node (before #17: accepted, and
    the walker fell)."""
    import rclpy
    from walker_msgs.msg import HipTorque

    from walker_ros import cdr
    from walker_ros.ros import qos

    stack = InProcessStack(tmp_path, PAPER, steps=12)
    node = rclpy.create_node("walker_test_torque_stranger")
    pub: list = []  # the stranger's publisher, from mid-stance 3 to mid-stance 6
    sent = [0]

    def forge(data) -> None:
        stamp = cdr.leading_stamp_ns(data)
        sim = stack.nodes["sim"]
        step = sim.proto.last_mid_step
        if step >= 6 and pub:
            node.destroy_publisher(pub.pop())
        if stamp is None or not 3 <= step < 6:
            return
        if not pub:
            pub.append(node.create_publisher(HipTorque, f"/walker/{qos.HIP_TORQUE}", qos.CONTROL))
        tick = sim.ts.tick_of_ns(stamp)
        pub[0].publish(HipTorque(tick=tick, step=step, swing_active=True, effort=0.5))
        sent[0] += 1

    from sensor_msgs.msg import JointState

    node.create_subscription(
        JointState, f"/walker/{qos.JOINT_STATES}", forge, qos.CONTROL, raw=True
    )
    codes = stack.run_with(node)
    assert set(codes.values()) == {0}, codes  # the walker did not fall
    assert sent[0] > 50
    msgs = read_topics(stack.bag)
    assert rejected_by(msgs, "sim").get(qos.HIP_TORQUE, 0) >= 50
    # no joint state ever carried the forged effort (0.5 N m, as HipTorque's effort is SI) as the
    # torque applied
    si_effort = 0.5
    assert all(
        abs(js.effort[-1] - si_effort) > 1e-9
        for js in msgs["/walker/joint_states"]
        if len(js.effort)
    )


def test_a_strangers_run_end_ends_no_node(tmp_path):
    """Every node ends on the run's end (walker_msgs/RunEnd): one from another node is refused,
    and the run walks to its own end. (The real end must come after the refusal has drained -
    1 s after the stranger left - or it is refused too: a run of 40 steps, the stranger gone at
    step 4.)"""
    from walker_ros.ros import qos

    forged = _forge("RunEnd", steps=3, ticks=700, status=0, reason="forged")
    msgs, _ = _attacked_run(tmp_path, [(qos.RUN_END, forged)], start=2, leave=4, steps=40)
    ends = [e for e in msgs["/walker/run_end"] if e.reason != "forged"]
    assert len(ends) == 1 and ends[0].steps == 40
    _assert_refused_reported_and_recovered(
        msgs, tmp_path, 40, "slope_estimator", qos.RUN_END, lambda m: False
    )


class _Deaf:
    """Wraps the recorder's subscription callbacks of the per-tick topics so that their messages
    number ``first`` to ``first + count - 1`` never arrive: what a recorder cut off from the
    simulator for a while sees, without the stop's race with the middleware (a SIGSTOPped
    recorder sometimes holds the simulator in the shared-memory transport instead, and then
    nothing is lost). Those messages are counted here, per topic."""

    def __init__(self, monkeypatch, first: int, count: int) -> None:
        from walker_ros.bag import gaps
        from walker_ros.ros.nodes.recorder_node import RecorderNode

        self.first, self.count = first, count
        self.seen: dict[str, int] = {t: 0 for t in gaps.TICK_TOPICS}
        self.dropped: dict[str, int] = {t: 0 for t in gaps.TICK_TOPICS}
        create = RecorderNode.create_subscription

        def create_subscription(node, cls, topic, callback, *args, **kwargs):
            if topic in self.seen:
                callback = self.wrap(topic, callback)
            return create(node, cls, topic, callback, *args, **kwargs)

        monkeypatch.setattr(RecorderNode, "create_subscription", create_subscription)

    def wrap(self, topic: str, callback):
        def deaf(data) -> None:
            k = self.seen[topic]
            self.seen[topic] += 1
            if self.first <= k < self.first + self.count:
                self.dropped[topic] += 1
                return
            callback(data)

        return deaf


def test_ticks_the_recorder_never_received_are_in_its_status_the_bag_info_and_the_analysis(
    tmp_path, monkeypatch, capfd
):
    """300 ticks of /clock and of the joint states that never reached the recorder, in the
    middle of a run: the recorder writes a gap record per topic, says INCOMPLETE and ends with
    ``DATA_LOST`` (which the launcher reports, test/cli/test_walker_stack.py), ``walker_bag info``
    lists the gaps and exits ``DATA_DAMAGED``, and the analysis marks the run - counted against
    the bag's own stamps and against what the simulator says it published."""
    import json
    import subprocess

    from conftest import PYTHON

    from walker_ros import exit_codes
    from walker_ros.bag.gaps import gaps_in, summary
    from walker_ros.bag.reader import ScanResult, scan

    first, count = 400, 300
    deaf = _Deaf(monkeypatch, first, count)
    stack = InProcessStack(tmp_path, PAPER, steps=12)
    sim = stack.nodes["sim"]
    try:
        codes = stack.run(timeout=600)
    finally:
        stack.shutdown()
    out = capfd.readouterr().out
    assert deaf.dropped == {"/clock": count, "/walker/joint_states": count}, deaf.dropped
    assert codes["recorder"] == exit_codes.DATA_LOST, codes
    assert {c for n, c in codes.items() if n != "recorder"} == {0}, codes
    assert "recorder: INCOMPLETE" in out, out
    res = ScanResult()
    for _ in scan(stack.bag, res):
        pass
    assert res.complete and not res.damaged, res.problem  # the file is whole; ticks are missing
    lost = summary(gaps_in(res.metadata))
    assert lost == {"/clock": count, "/walker/joint_states": count}, lost
    stamps = tick_stamps_s(read_topics(stack.bag))
    clock_s, js_s = stamps["/clock"], stamps["/walker/joint_states"]
    assert ticks_missing(clock_s, 200.0) == count and ticks_missing(js_s, 200.0) == count
    counters = sim.counters  # what the simulator says it published
    sent = {k.removeprefix("published "): n for k, n in counters.items() if "published " in k}
    assert sent["/clock"] == len(clock_s) + count, (sent, len(clock_s))
    assert sent["/walker/joint_states"] == len(js_s) + count, (sent, len(js_s))

    info = subprocess.run(
        [PYTHON, "-m", "walker_ros.cli.bag", "info", str(stack.bag)],
        capture_output=True, text=True, cwd=ROOT, timeout=120,
    )  # fmt: skip
    assert info.returncode == exit_codes.DATA_DAMAGED, info.stdout + info.stderr
    assert "INCOMPLETE" in info.stdout and "lost while recording: /clock" in info.stdout
    assert "lost while recording: /walker/joint_states" in info.stdout
    res_a = subprocess.run(
        [PYTHON, "-m", "walker_ros.cli.analyze", str(stack.bag), "--out", str(tmp_path / "a"),
         "--no-gif", "--quiet"],
        capture_output=True, text=True, cwd=ROOT, timeout=300,
    )  # fmt: skip
    assert res_a.returncode == 0, res_a.stderr
    report = (tmp_path / "a" / "report.md").read_text()
    assert "LOST DATA while recording: /clock" in report
    summary_json = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert summary_json["ticks_lost_in_recording"] == lost
