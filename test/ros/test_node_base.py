"""The publish/subscribe base of the nodes (walker_ros/ros/node_base.py): parameter events
stamped in sim time, and a message for several step joins (put_steps).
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

