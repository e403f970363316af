"""The recorder's ready report (walker_ros/ros/nodes/recorder_node.py ``_owners_matched``): it
waits until its reader of each stack topic has matched every writer of the topic's owner that the
graph shows. The graph and the readers are stand-ins here, so each case is exact; the stack tests
run the real one."""

from __future__ import annotations

from types import SimpleNamespace

from walker_ros.ros import qos
from walker_ros.ros.nodes.recorder_node import RecorderNode
from walker_ros.ros.ownership import OWNERS


class _Logger:
    def __init__(self) -> None:
        self.lines: list[str] = []

    def info(self, text: str) -> None:
        self.lines.append(text)


def _recorder(writers: dict[str, list[str]], matched: dict[str, int]):
    """A stand-in with what ``_owners_matched`` reads: ``writers`` topic -> the node names of its
    publishers in the graph, ``matched`` topic -> the writers its reader has matched."""
    log = _Logger()
    fake = SimpleNamespace(
        subs={
            f"/walker/{t}": SimpleNamespace(get_publisher_count=lambda t=t: matched.get(t, 0))
            for t in OWNERS
        },
        unmatched_seen=set(),
        resolve_topic_name=lambda rel: f"/walker/{rel}",
        get_publishers_info_by_topic=lambda topic: [
            SimpleNamespace(node_name=n) for n in writers.get(topic.rsplit("/", 1)[-1], [])
        ],
        get_logger=lambda: log,
    )
    return fake, log


def _owners_everywhere() -> dict[str, list[str]]:
    return {t: [owner] for t, owner in OWNERS.items()}


def test_ready_when_every_owner_writer_is_matched():
    fake, log = _recorder(_owners_everywhere(), {t: 1 for t in OWNERS})
    assert RecorderNode._owners_matched(fake)
    assert not log.lines


def test_not_ready_while_one_owner_writer_is_unmatched_and_said_once():
    matched = {t: 1 for t in OWNERS}
    matched[qos.STEP_COMMAND] = 0
    fake, log = _recorder(_owners_everywhere(), matched)
    assert not RecorderNode._owners_matched(fake)
    assert not RecorderNode._owners_matched(fake)
    assert len(log.lines) == 1 and f"/walker/{qos.STEP_COMMAND}" in log.lines[0]
    assert "dclf_controller" in log.lines[0]


def test_an_owner_not_in_the_graph_yet_or_a_strangers_writer_does_not_hold_it():
    # a passive run has no controllers; a stranger's writer that the reader has not matched
    # (say, an incompatible QoS) must not keep the recorder, and so the sim, from starting
    writers = {t: [o] for t, o in OWNERS.items() if o == "sim"}
    writers[qos.STEP_COMMAND] = ["someone_else"]
    fake, _ = _recorder(writers, {t: 1 for t, o in OWNERS.items() if o == "sim"})
    assert RecorderNode._owners_matched(fake)


def test_two_writers_of_one_owner_need_two_matches():
    writers = _owners_everywhere()
    writers[qos.HIP_TORQUE] = ["swing_controller", "swing_controller"]  # a restart's overlap
    matched = {t: 1 for t in OWNERS}
    fake, _ = _recorder(writers, matched)
    assert not RecorderNode._owners_matched(fake)
    matched[qos.HIP_TORQUE] = 2
    assert RecorderNode._owners_matched(fake)
