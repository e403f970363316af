"""Who may publish what in a run: every control and event topic has one owner, a node of the
stack, and a node takes a message on such a topic only from a publisher of that node (#17, #20).

Two ways of deciding it, both from the graph (``get_publishers_info_by_topic``: node name,
namespace and endpoint GID of every publisher):

- ``MatchGuard`` (the default, any executor): a message reaches a reader only from a writer it
  has matched, so a subscription whose matched writers are all the owner's can take every message
  without looking at it. The verdict is made from the graph when the subscription's matched count
  changes (its ``matched`` event, and a 1.5 us ``get_publisher_count()`` per message that
  notices a change the event has not reported yet) and kept until the next change. While a
  stranger's writer is matched, messages on that topic cannot be told apart: every one is refused
  and counted, the node reports the stranger (diagnostics ERROR, one log line), and the simulator
  walks its fallbacks until the stranger has gone; messages are refused for ``DRAIN_S`` more after
  it has gone (a departed writer's samples still queued are its). While a matched writer is not
  known to the graph yet (its node name not discovered), messages are held up to ``HOLD_S`` and
  taken when the verdict is clean, refused when a stranger was found or an unknown writer left
  before it was known. Its price per message: one C call; it needs no message info, so the nodes
  spin rclpy's EventsExecutor (``make bench`` shows both).
- ``TopicOwner`` (``WALKER_ROS_OWNER_CHECKS=message``, SingleThreadedExecutor): each message's
  publisher GID (message info) against the owner's; a stranger's messages are refused one by one
  and the owner's still taken, so the run walks on under control beside a stranger - at about a
  third of the loop's speed. (Neither check tells apart two nodes of the same name: two stacks
  in one domain and namespace both have a ``/walker/sim``.)

Each message's publisher is known by its GID (``MessageInfo.publisher_gid``, the DDS writer's
id); the GIDs of a topic's owner come from the graph (``get_publishers_info_by_topic``: node
name, namespace and endpoint GID of every publisher), looked up again whenever a message comes
from a GID not known yet (a restarted owner has a new one). A message from a GID the graph does
not know yet (its participant's node names not discovered yet; seen for a latched message that
arrives with the match) is held up to ``HOLD_S`` and then taken or rejected.

What it protects against: any participant in the run's domain that is not the owner node - a
second stack, a replay, a tool or script publishing on a stack topic. What not: a participant
that names its node like the owner (the graph then shows two owners, and both are taken), and
anything that reads or writes the DDS traffic directly; for those, SROS2 (authentication and
access control per node) is the way on a full ROS 2 install. /walker/disturbance is open on
purpose (walker_push), and rclpy's own /clock reader is not checked.
"""

from __future__ import annotations

import math
import os
import time
from collections import deque

from walker_ros.ros import qos

#: topic (relative to the namespace) -> the stack node that publishes it
OWNERS: dict[str, str] = {
    qos.MID_STANCE: "sim",
    qos.FOOT_STRIKE: "sim",
    qos.CONTACT: "sim",
    qos.JOINT_STATES: "sim",
    qos.RUN_END: "sim",
    qos.SLOPE_ESTIMATE: "slope_estimator",
    qos.GAIT_REFERENCE: "gait_supervisor",
    qos.STEP_COMMAND: "dclf_controller",
    qos.PUSH_OFF: "dclf_controller",
    qos.HIP_TORQUE: "swing_controller",
}
#: the node name the graph gives an endpoint whose participant's node names are not known yet
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
#: seconds a message from a publisher the graph does not know yet is held
HOLD_S = 2.0
#: seconds a topic stays refused after its last stranger has gone (its queued samples)
DRAIN_S = 1.0
#: how the nodes check owners: ``graph`` (MatchGuard, the default), ``message`` (TopicOwner, per
#: message, SingleThreadedExecutor) or ``off`` (the handlers' own checks only: fuzzing them, and
#: ``make bench``'s price of the checks)
OWNER_CHECKS_ENV = "WALKER_ROS_OWNER_CHECKS"
OWNER_CHECK_MODES = ("graph", "message", "off")


def owner_check_mode() -> str:
    """The owner check of this process (``OWNER_CHECKS_ENV``); a value that is not a mode is an
    error that names the allowed ones."""
    mode = os.environ.get(OWNER_CHECKS_ENV, "graph")
    if mode not in OWNER_CHECK_MODES:
        raise ValueError(
            f"{OWNER_CHECKS_ENV}={mode!r} is not one of {', '.join(OWNER_CHECK_MODES)}"
        )
    return mode


class MatchGuard:
    """The graph-based owner check of one subscription (see the module docstring).

    ``admit()`` per message: True (take it), a reason (refuse it) or None (hold it: a matched
    writer is not known yet). ``on_graph_change()`` when the subscription's matches change.
    ``poisoned``: an unknown writer left, or a stranger was found, while messages were held."""

    def __init__(self, node, topic: str, owner: str, subscription=None) -> None:
        self.node = node
        self.topic = node.resolve_topic_name(topic)
        self.owner = owner
        self.namespace = node.get_namespace()
        self.sub = subscription
        self.matched = -1  # the matched count the verdict was made for
        self.verdict: bool | str | None = None
        self.strangers: set[str] = set()  # every stranger seen on this topic (node names)
        self.refuse_until = 0.0  # monotonic: the drain after the last stranger went
        self.unknown_gids: set[bytes] = set()
        self.poisoned = False
        self.held: deque = deque(maxlen=256)  # (deadline, payload) in arrival order
        self.refreshes = 0
        #: messages were refused since the verdict was last clean (the node then takes up the
        #: run where it is: ``WalkerNode._owner_back``)
        self.refusing = False

    def _matched_now(self) -> int:
        return self.sub.get_publisher_count() if self.sub is not None else -1

    def on_graph_change(self) -> None:
        self._refresh(self._matched_now())

    def _refresh(self, matched: int) -> None:
        self.refreshes += 1
        owned = 0
        strangers: list[str] = []
        unknown: set[bytes] = set()
        listed: set[bytes] = set()
        for info in self.node.get_publishers_info_by_topic(self.topic):
            listed.add(bytes(info.endpoint_gid))
            if info.node_name == UNKNOWN_NODE:
                unknown.add(bytes(info.endpoint_gid))
            elif info.node_name == self.owner and info.node_namespace == self.namespace:
                owned += 1
            else:
                strangers.append(f"{info.node_namespace.rstrip('/')}/{info.node_name}")
        if self.held and (self.unknown_gids - listed):
            self.poisoned = True  # a writer left before the graph said whose it was
        self.unknown_gids = unknown
        now = time.monotonic()
        if strangers:
            if self.held:
                self.poisoned = True
            self.strangers.update(strangers)
            self.refuse_until = math.inf
            self.verdict = (
                f"{', '.join(sorted(set(strangers)))} also publishes on {self.topic}, which only "
                f"{self.owner} may: its messages cannot be told from the owner's, so none is "
                "taken while it is there"
            )
        else:
            if self.refuse_until == math.inf:
                self.refuse_until = now + DRAIN_S
            if unknown or (matched >= 0 and matched > owned):
                self.verdict = None
            elif now < self.refuse_until:
                self.verdict = f"a stranger published on {self.topic} less than {DRAIN_S:g} s ago"
            else:
                self.verdict = True
        self.matched = matched

    def admit(self) -> bool | str | None:
        matched = self._matched_now()
        if matched != self.matched or self.verdict is not True:
            self._refresh(matched)
            if isinstance(self.verdict, str):
                self.refusing = True
        return self.verdict

    def hold(self, payload) -> None:
        if not self.held:
            self.poisoned = False
        self.held.append((time.monotonic() + HOLD_S, payload))

    def release(self):
        """The held messages decided now, in arrival order: (verdict, payload)."""
        out = []
        if not self.held:
            return out
        verdict = self.admit()
        if self.poisoned and verdict is not None:
            verdict = (
                f"held while a writer of {self.topic} was not known, which then left or was a "
                "stranger"
            )
        while self.held:
            deadline, payload = self.held[0]
            v = verdict
            if v is None:
                if time.monotonic() < deadline:
                    break
                v = f"from a publisher unknown to the graph after {HOLD_S:g} s"
            self.held.popleft()
            out.append((v, payload))
        if not self.held:
            self.poisoned = False
        return out


class TopicOwner:
    """The owner check of one subscription: ``admit(gid)`` says whether a message from the
    publisher ``gid`` is the owner's (True), not (a reason), or not known yet (None: hold it)."""

    def __init__(self, node, topic: str, owner: str) -> None:
        self.node = node
        self.topic = node.resolve_topic_name(topic)
        self.owner = owner
        self.namespace = node.get_namespace()
        self.owned: set[bytes] = set()
        self.others: dict[bytes, str] = {}
        self.held: deque = deque(maxlen=256)  # (deadline, gid, payload) in arrival order

    def _refresh(self) -> None:
        self.owned.clear()
        self.others.clear()
        for info in self.node.get_publishers_info_by_topic(self.topic):
            gid = bytes(info.endpoint_gid)
            if info.node_name == UNKNOWN_NODE:
                continue  # its participant's node names are not discovered yet: not known
            if info.node_name == self.owner and info.node_namespace == self.namespace:
                self.owned.add(gid)
            else:
                ns = info.node_namespace.rstrip("/")
                self.others[gid] = f"{ns}/{info.node_name}"

    def admit(self, gid: bytes) -> bool | str | None:
        if gid in self.owned:
            return True
        self._refresh()
        if gid in self.owned:
            return True
        if gid in self.others:
            return f"published by {self.others[gid]}, not by its owner {self.owner}"
        return None

    def hold(self, gid: bytes, payload) -> None:
        self.held.append((time.monotonic() + HOLD_S, gid, payload))

    def release(self):
        """The held messages decided now, in arrival order: (verdict, payload); the undecided
        ones stay held (a later one never overtakes an earlier one)."""
        out = []
        while self.held:
            deadline, gid, payload = self.held[0]
            verdict = self.admit(gid)
            if verdict is None:
                if time.monotonic() < deadline:
                    break
                verdict = f"from a publisher unknown to the graph after {HOLD_S:g} s"
            self.held.popleft()
            out.append((verdict, payload))
        return out
