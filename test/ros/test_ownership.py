"""The owner check of a subscription (walker_ros/ros/ownership.py), in process, with a graph
given by the test: the owner's GIDs are taken, anyone else's rejected naming the publisher, an
unknown GID held until the graph knows it (or for at most HOLD_S)."""

from __future__ import annotations

from dataclasses import dataclass

from walker_ros.ros import ownership


@dataclass
class _Info:
    node_name: str
    node_namespace: str
    endpoint_gid: list


class _Node:
    def __init__(self) -> None:
        self.publishers: list[_Info] = []
        self.lookups = 0

    def resolve_topic_name(self, topic: str) -> str:
        return f"/walker/{topic}"

    def get_namespace(self) -> str:
        return "/walker"

    def get_publishers_info_by_topic(self, topic: str) -> list[_Info]:
        assert topic == "/walker/step_command"
        self.lookups += 1
        return list(self.publishers)


def _gid(n: int) -> bytes:
    return bytes([n] * 16)


def test_the_owner_is_taken_others_are_rejected_by_name_and_a_restarted_owner_is_found():
    node = _Node()
    node.publishers = [
        _Info("dclf_controller", "/walker", list(_gid(1))),
        _Info("dclf_controller", "/other", list(_gid(2))),  # same name, another namespace
        _Info("forger", "/", list(_gid(3))),
    ]
    check = ownership.TopicOwner(node, "step_command", "dclf_controller")
    assert check.admit(_gid(1)) is True
    looked = node.lookups
    assert check.admit(_gid(1)) is True and node.lookups == looked  # known: no graph lookup
    assert "/other/dclf_controller" in check.admit(_gid(2))
    assert "forger" in check.admit(_gid(3)) and "not by its owner dclf_controller" in check.admit(
        _gid(3)
    )
    node.publishers = [_Info("dclf_controller", "/walker", list(_gid(9)))]  # restarted
    assert check.admit(_gid(9)) is True
    assert check.admit(_gid(1)) is None  # gone from the graph: unknown now, not the owner


def test_a_message_from_a_publisher_not_yet_in_the_graph_is_held_then_decided(monkeypatch):
    node = _Node()
    check = ownership.TopicOwner(node, "step_command", "dclf_controller")
    assert check.admit(_gid(5)) is None
    check.hold(_gid(5), "first")
    check.hold(_gid(6), "second")
    assert check.release() == []  # still unknown, within HOLD_S: kept, in order
    node.publishers = [_Info("dclf_controller", "/walker", list(_gid(5)))]
    assert check.release() == [(True, "first")]  # the second is still unknown
    now = [1e9]
    monkeypatch.setattr(ownership.time, "monotonic", lambda: now[0])
    out = check.release()
    assert len(out) == 1 and out[0][1] == "second" and "unknown to the graph" in out[0][0]
    assert not check.held


class _Sub:
    """A subscription's matched-writer count, as the test sets it."""

    def __init__(self) -> None:
        self.matched = 0

    def get_publisher_count(self) -> int:
        return self.matched


def _guard(node: _Node, sub: _Sub) -> ownership.MatchGuard:
    return ownership.MatchGuard(node, "step_command", "dclf_controller", sub)


def test_match_guard_takes_the_owner_without_a_graph_lookup_per_message():
    node, sub = _Node(), _Sub()
    node.publishers = [_Info("dclf_controller", "/walker", list(_gid(1)))]
    sub.matched = 1
    guard = _guard(node, sub)
    assert guard.admit() is True
    looked = node.lookups
    for _ in range(100):
        assert guard.admit() is True
    assert node.lookups == looked  # the verdict holds until the matches change


def test_match_guard_refuses_every_message_while_a_stranger_is_matched_and_drains_after(
    monkeypatch,
):
    now = [100.0]
    monkeypatch.setattr(ownership.time, "monotonic", lambda: now[0])
    node, sub = _Node(), _Sub()
    owner = _Info("dclf_controller", "/walker", list(_gid(1)))
    node.publishers, sub.matched = [owner], 1
    guard = _guard(node, sub)
    assert guard.admit() is True
    # a stranger matches (also one with the owner's name in another namespace)
    node.publishers = [owner, _Info("dclf_controller", "/other", list(_gid(2)))]
    sub.matched = 2
    verdict = guard.admit()
    assert isinstance(verdict, str) and "/other/dclf_controller" in verdict
    assert guard.strangers == {"/other/dclf_controller"}
    # it leaves: its samples may still be queued, so the topic stays refused for DRAIN_S
    node.publishers, sub.matched = [owner], 1
    guard.on_graph_change()
    assert isinstance(guard.admit(), str)
    now[0] += ownership.DRAIN_S + 0.01
    assert guard.admit() is True


def test_match_guard_notices_a_new_writer_from_the_count_before_any_event():
    node, sub = _Node(), _Sub()
    owner = _Info("dclf_controller", "/walker", list(_gid(1)))
    node.publishers, sub.matched = [owner], 1
    guard = _guard(node, sub)
    assert guard.admit() is True
    # matched, but not in the graph yet (its node name unknown, or not listed at all): held
    node.publishers = [owner, _Info(ownership.UNKNOWN_NODE, "/", list(_gid(5)))]
    sub.matched = 2
    assert guard.admit() is None
    node.publishers = [owner]
    assert guard.admit() is None  # two matched, one known owner


def test_match_guard_releases_held_messages_only_when_the_unknown_writer_proved_the_owners(
    monkeypatch,
):
    now = [0.0]
    monkeypatch.setattr(ownership.time, "monotonic", lambda: now[0])
    node, sub = _Node(), _Sub()
    node.publishers = [_Info(ownership.UNKNOWN_NODE, "/", list(_gid(1)))]
    sub.matched = 1
    guard = _guard(node, sub)
    assert guard.admit() is None
    guard.hold("a")
    guard.hold("b")
    assert guard.release() == []  # still unknown: kept, in order
    node.publishers = [_Info("dclf_controller", "/walker", list(_gid(1)))]  # it is the owner
    assert guard.release() == [(True, "a"), (True, "b")]
    # an unknown writer that leaves before the graph names it: what it sent is refused
    node.publishers = [
        _Info("dclf_controller", "/walker", list(_gid(1))),
        _Info(ownership.UNKNOWN_NODE, "/", list(_gid(7))),
    ]
    sub.matched = 2
    assert guard.admit() is None
    guard.hold("forged?")
    node.publishers = [_Info("dclf_controller", "/walker", list(_gid(1)))]
    sub.matched = 1
    ((verdict, payload),) = guard.release()
    assert payload == "forged?" and isinstance(verdict, str) and "left" in verdict
    # a writer never known within HOLD_S: refused
    node.publishers = [_Info(ownership.UNKNOWN_NODE, "/", list(_gid(8)))]
    guard.on_graph_change()  # the matched event of the swap (the count alone did not change)
    assert guard.admit() is None
    guard.hold("late")
    now[0] += ownership.HOLD_S + 0.1
    ((verdict, payload),) = guard.release()
    assert payload == "late" and "unknown to the graph" in verdict


def test_owner_check_mode_names_the_allowed_values(monkeypatch):
    monkeypatch.setenv(ownership.OWNER_CHECKS_ENV, "fast")
    try:
        ownership.owner_check_mode()
    except ValueError as exc:
        assert "graph, message, off" in str(exc)
    else:
        raise AssertionError("a bad mode was accepted")
