"""The publish/subscribe base of the nodes (walker_ros/ros/node_base.py): parameter events
stamped in sim time, and the validate-reject-join of the event callbacks (take_step, put_steps).
"""

from __future__ import annotations

import pytest


@pytest.mark.parametrize("use_sim_time", [None, True])
def test_every_parameter_event_of_a_node_is_stamped_in_sim_time(monkeypatch, use_sim_time):
    # None: a node that sets its own sim time (the simulator, the recorder); True: the others
    import rclpy.publisher
    from rcl_interfaces.msg import ParameterEvent

    from walker_ros.ros.node_base import WalkerNode

    stamps: list[tuple[str, int]] = []
    publish = rclpy.publisher.Publisher.publish

    def spy(self, msg):
        if isinstance(msg, ParameterEvent):
            names = [p.name for p in msg.new_parameters] + [p.name for p in msg.changed_parameters]
            stamps.extend((n, msg.stamp.sec * 10**9 + msg.stamp.nanosec) for n in names)
        return publish(self, msg)

    monkeypatch.setattr(rclpy.publisher.Publisher, "publish", spy)

    class Probe(WalkerNode):
        USE_SIM_TIME = use_sim_time

    import rclpy

    rclpy.init(args=["probe"])
    node = Probe(f"stamp_probe_{'own' if use_sim_time is None else 'sim'}")
    try:
        names = {n for n, _ in stamps}
        assert {"use_sim_time", "start_type_description_service"} <= names, stamps
        assert all(ns == 0 for _, ns in stamps), stamps  # sim time 0: no /clock yet
    finally:
        node.destroy_node()
        rclpy.shutdown()


def test_a_node_on_its_own_sim_time_stamps_with_the_latest_time_it_was_given(monkeypatch):
    """set_sim_time_ns is lazy (the clock's override is made when the clock is read): whatever
    reads the clock afterwards - get_clock(), rclpy's parameter events - reads the latest."""
    import rclpy
    import rclpy.publisher
    from rcl_interfaces.msg import ParameterEvent
    from rclpy.parameter import Parameter

    from walker_ros.ros.node_base import WalkerNode

    stamps: list[tuple[str, int]] = []
    publish = rclpy.publisher.Publisher.publish

    def spy(self, msg):
        if isinstance(msg, ParameterEvent):
            for p in [*msg.new_parameters, *msg.changed_parameters]:
                stamps.append((p.name, msg.stamp.sec * 10**9 + msg.stamp.nanosec))
        return publish(self, msg)

    monkeypatch.setattr(rclpy.publisher.Publisher, "publish", spy)

    class Probe(WalkerNode):
        USE_SIM_TIME = None

    rclpy.init(args=["probe"])
    node = Probe("lazy_clock_probe")
    try:
        node.declare_parameter("probe_value", 1)
        for ns in (1_500_000_000, 7_250_000_001):
            node.set_sim_time_ns(ns - 1)
            node.set_sim_time_ns(ns)  # the last one counts
            node.set_parameters([Parameter("probe_value", value=ns)])
            assert stamps[-1] == ("probe_value", ns), stamps
            assert node.get_clock().now().nanoseconds == ns
    finally:
        node.destroy_node()
        rclpy.shutdown()


def test_a_message_for_several_joins_is_taken_by_each_that_can_place_it_and_rejected_once():
    """WalkerNode.put_steps (the DCLF node's slope estimate serves its mid-stance and its contact
    joins): a step that one join can place is taken there and not counted as rejected; a step
    that no join can place is rejected and counted once, not once per join."""
    from collections import Counter

    from walker_ros.core.control.step_join import StepJoin
    from walker_ros.ros.node_base import WalkerNode

    class Node:  # the part of a WalkerNode that put_steps uses
        def __init__(self):
            self.rejected = Counter()
            self.why = []

        def reject(self, topic, why):
            self.rejected[topic] += 1
            self.why.append(why)

    node = Node()
    mids = StepJoin("mid", {"estimate": -1})
    contacts = StepJoin("contact", {"estimate": 0})
    for k in range(20):
        mids.put("mid", k, f"m{k}")
    for k in range(3):
        contacts.put("contact", k, f"c{k}")  # the contacts' window is at step 2
    assert mids.problem("estimate", 2) is not None and contacts.problem("estimate", 2) is None
    got = WalkerNode.put_steps(node, [mids, contacts], "estimate", 2, "e2", "/t")
    assert got == [[], [(2, {"contact": "c2", "estimate": "e2"})]] and not node.rejected
    assert mids.problem("estimate", 18) is None and contacts.problem("estimate", 18) is not None
    got = WalkerNode.put_steps(node, [mids, contacts], "estimate", 18, "e18", "/t")
    assert got == [[(19, {"mid": "m19", "estimate": "e18"})], []] and not node.rejected
    assert WalkerNode.put_steps(node, [mids, contacts], "estimate", 2**31, "x", "/t") == [[], []]
    assert node.rejected == Counter({"/t": 1}) and str(2**31) in node.why[0]


def test_take_step_rejects_what_its_check_refuses_and_joins_the_rest():
    """WalkerNode.take_step, the one validate-reject-join of the DCLF and supervisor callbacks: a
    message its check refuses is rejected and counted once with the check's reason, and goes into
    no join; a good one is joined at its step, in one join or in each of several."""
    from collections import Counter
    from types import SimpleNamespace

    from walker_ros.core.control.step_join import StepJoin
    from walker_ros.ros.event_checks import forward_mid_stance_problem, slope_estimate_problem
    from walker_ros.ros.node_base import WalkerNode

    class Node:  # the part of a WalkerNode that take_step uses
        take_step = WalkerNode.take_step
        put_step = WalkerNode.put_step
        put_steps = WalkerNode.put_steps

        def __init__(self):
            self.rejected = Counter()
            self.why = []

        def reject(self, topic, why):
            self.rejected[topic] += 1
            self.why.append(why)

    node = Node()
    mids = StepJoin("mid", {"estimate": -1})
    contacts = StepJoin("contact", {"estimate": 0})
    backward = SimpleNamespace(step=3, theta_dot=0.2)
    assert node.take_step(mids, "mid", backward, "/mid", forward_mid_stance_problem) == []
    assert node.rejected == Counter({"/mid": 1}) and "not a forward velocity" in node.why[0]
    assert mids.problem("estimate", 2) is None  # nothing was put: the join has no step 3
    nan = SimpleNamespace(step=2, slope=float("nan"))
    got = node.take_step([mids, contacts], "estimate", nan, "/est", slope_estimate_problem)
    assert got == [[], []] and node.rejected["/est"] == 1 and node.why[1] == "slope nan"
    forward = SimpleNamespace(step=3, theta_dot=-0.2)
    assert node.take_step(mids, "mid", forward, "/mid", forward_mid_stance_problem) == []
    contacts.put("contact", 2, "c2")
    est = SimpleNamespace(step=2, slope=0.01)
    got = node.take_step([mids, contacts], "estimate", est, "/est", slope_estimate_problem)
    assert got == [
        [(3, {"mid": forward, "estimate": est})],
        [(2, {"contact": "c2", "estimate": est})],
    ]
    assert sum(node.rejected.values()) == 2  # no more rejections


def test_a_quiet_value_waits_for_the_heartbeat_and_any_other_change_is_sent_at_once(monkeypatch):
    """The recorder counts the diagnostics it records: were its message count a change to report
    at once, an idle recorder would report, record and fsync every second for ever."""
    import rclpy

    from walker_ros.ros import node_base, rclpy_compat
    from walker_ros.ros.node_base import WalkerNode
    from walker_ros.ros.nodes.recorder_node import RecorderNode

    assert {"messages", "flushes"} <= set(RecorderNode.DIAGNOSTICS_QUIET)

    class Probe(WalkerNode):
        DIAGNOSTICS_QUIET = ("count",)
        count, mode = 0, "a"

        def diagnostic_values(self) -> dict[str, str]:
            return {"count": str(self.count), "mode": self.mode}

    now = [1000.0]
    monkeypatch.setattr(node_base.time, "monotonic", lambda: now[0])
    rclpy.init(args=["probe"])
    node = Probe("quiet_probe")
    try:
        assert isinstance(node.get_logger(), rclpy_compat.FastLogger)
        sent: list[dict] = []
        monkeypatch.setattr(
            node._diag_pub,
            "publish",
            lambda arr: sent.append({kv.key: kv.value for kv in arr.status[0].values}),
        )
        node._diagnostics_due()
        node.count = 1  # quiet: waits
        now[0] += 1.0
        node._diagnostics_due()
        node.mode = "b"  # not quiet: at once, with the count as it is now
        now[0] += 1.0
        node._diagnostics_due()
        node.count = 2
        now[0] += 1.0
        node._diagnostics_due()
        now[0] += node.DIAGNOSTICS_HEARTBEAT_S  # the heartbeat carries the quiet change
        node._diagnostics_due()
        assert [(d["count"], d["mode"]) for d in sent] == [("0", "a"), ("1", "b"), ("2", "b")]
    finally:
        node.destroy_node()
        rclpy.shutdown()


def test_a_sim_whose_graph_is_not_up_looks_for_it_ten_times_a_second_then_twice(monkeypatch):
    """Start-up is fast (a launcher's stack is up in 1-3 s); a sim still waiting after
    START_POLL_FAST_S waits for someone, and its polling was most of its idle CPU. The start
    timeout still ends it."""
    import rclpy

    from walker_ros import exit_codes
    from walker_ros.ros.nodes import sim_node

    now = [500.0]
    monkeypatch.setattr(sim_node.time, "monotonic", lambda: now[0])
    rclpy.init(args=["probe"])
    node = sim_node.SimNode(
        ["--ros-args", "-p", "wait_for_nodes:=['nobody']", "-p", "start_timeout_s:=30.0"]
    )
    try:
        period = lambda: node.start_timer.timer_period_ns / 1e9  # noqa: E731
        assert period() == pytest.approx(sim_node.START_POLL_S)
        now[0] += sim_node.START_POLL_FAST_S - 0.5
        node.try_start()
        assert period() == pytest.approx(sim_node.START_POLL_S)
        now[0] += 1.0
        node.try_start()
        assert (
            period() == pytest.approx(sim_node.START_POLL_SLOW_S)
            and not node.start_timer.is_canceled()
        )
        assert node.exit_code is None
        now[0] += 30.0
        node.try_start()
        assert node.exit_code == exit_codes.START_TIMEOUT
    finally:
        node.destroy_node()
        rclpy.shutdown()


def test_a_publish_that_blocks_inside_the_middleware_is_counted_timed_and_reported():
    """A stopped reader can hold a writer's publish call inside Fast DDS (docs/reliability.md):
    a write longer than PUBLISH_BLOCKED_S is counted, the longest kept in ms, and reported with
    its topic; quick writes are only counted as sent."""
    import time
    from collections import Counter

    from walker_ros.ros.node_base import (
        BLOCKED_KEY,
        BLOCKED_TOTAL_KEY,
        LONGEST_BLOCKED_KEY,
        PUBLISH_BLOCKED_S,
        CountingPublisher,
    )

    class Writer:
        topic_name = "/walker/joint_states"

        def __init__(self) -> None:
            self.hold_s = 0.0

        def publish(self, msg) -> None:
            time.sleep(self.hold_s)

    w, counters, told = Writer(), Counter(), []
    pub = CountingPublisher(w, counters, None, lambda topic, s: told.append((topic, s)))
    for _ in range(3):
        pub.publish(b"x")
    assert counters["published /walker/joint_states"] == 3
    assert not told and not {BLOCKED_KEY, BLOCKED_TOTAL_KEY, LONGEST_BLOCKED_KEY} & set(counters)
    for hold in (PUBLISH_BLOCKED_S + 0.2, PUBLISH_BLOCKED_S + 0.05):
        w.hold_s = hold
        pub.publish(b"x")
    assert counters["published /walker/joint_states"] == 5
    assert counters[BLOCKED_KEY] == 2
    # the longer of the two, and the sum of both, in ms
    assert counters[LONGEST_BLOCKED_KEY] == round(1000 * max(s for _, s in told))
    assert counters[BLOCKED_TOTAL_KEY] == sum(round(1000 * s) for _, s in told)
    assert [t for t, _ in told] == ["/walker/joint_states"] * 2
    assert told[0][1] >= PUBLISH_BLOCKED_S + 0.2 and told[1][1] >= PUBLISH_BLOCKED_S + 0.05
