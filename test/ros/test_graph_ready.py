"""The start condition of a run (walker_ros/ros/node_base.py ``graph_ready``), above all its
check of what the recorder reports it has matched (its ``matched_writers``): the sim's graph
cannot show whether another node's writer and the recorder's reader have matched, and a short run
under load once began before they had and lost every step command. The graph is a stand-in here,
so each case is exact; the stack tests run the real one."""

from __future__ import annotations

from types import SimpleNamespace

from walker_ros.ros.node_base import WalkerNode

WAITED = ["slope_estimator", "dclf_controller", "recorder"]
TOPICS = {  # topic -> the nodes that publish it
    "/clock": ["sim"],
    "/walker/step_command": ["dclf_controller"],
    "/walker/slope_estimate": ["slope_estimator"],
    "/parameter_events": ["sim", "slope_estimator", "dclf_controller", "recorder"],
    "/rosout": ["sim", "dclf_controller"],
    "/walker/recorder/recorded_clock": ["recorder"],
}


def _sim(topics: dict[str, list[str]], recorder_subscribes: bool = True):
    """A stand-in sim with the graph calls ``graph_ready`` makes."""
    info = SimpleNamespace
    return SimpleNamespace(
        get_name=lambda: "sim",
        get_node_names=lambda: ["sim", *WAITED],
        get_topic_names_and_types=lambda: [(t, ["x"]) for t in topics],
        get_publishers_info_by_topic=lambda t: [info(node_name=n) for n in topics[t]],
        get_subscriptions_info_by_topic=lambda t: (
            [info(node_name="recorder")] if recorder_subscribes else []
        ),
        count_publishers=lambda t: 1,
        resolve_topic_name=lambda t: t,
    )


def _ready(sim, matched) -> bool:
    return WalkerNode.graph_ready(sim, WAITED, [], [], "recorder", matched)


def _all_matched(topics) -> dict[str, int]:
    return {t: len([n for n in nodes if n != "recorder"]) for t, nodes in topics.items()}


def test_ready_once_the_recorder_has_matched_every_writer_of_the_waited_for_nodes():
    assert _ready(_sim(TOPICS), _all_matched(TOPICS))


def test_not_ready_while_the_recorder_lacks_one_writer_or_has_not_reported():
    sim = _sim(TOPICS)
    for topic in ("/walker/step_command", "/parameter_events", "/clock"):
        matched = _all_matched(TOPICS)
        matched[topic] -= 1
        assert not _ready(sim, matched), topic
    assert not _ready(sim, {})  # no report yet
    assert not _ready(_sim(TOPICS, recorder_subscribes=False), _all_matched(TOPICS))


def test_a_strangers_writer_and_the_recorders_own_do_not_hold_the_start():
    # a writer the recorder cannot match (an incompatible QoS, say) on a stack topic, from a
    # node the sim does not wait for, must not keep the run from starting
    topics = dict(TOPICS, **{"/walker/step_command": ["dclf_controller", "someone_else"]})
    matched = _all_matched(TOPICS)
    assert _ready(_sim(topics), matched)
    # more matched than the graph shows (the stranger's, the recorder's own): ready
    matched["/parameter_events"] += 2
    assert _ready(_sim(topics), matched)


def test_without_a_report_to_compare_the_old_check_stands():
    # graph_ready's callers that do not pass what the recorder matched (None)
    assert WalkerNode.graph_ready(_sim(TOPICS), WAITED, [], [], "recorder")
