"""The QoS of every walker topic, chosen on purpose and in one place.

- ``EVENTS`` (mid-stance, contact, strike, fall, terrain, slope estimate, gait reference, step
  command, push-off):
  reliable, transient-local, last 10. Nothing may be lost in lockstep, and a node that joins late
  or is restarted gets the recent events and can resume; every consumer matches events by step,
  so a replayed old one is ignored.
- ``CONTROL`` (joint states, hip torque): reliable, transient-local, last ``LOCKSTEP_DEPTH``. The
  depth is the writer's buffer for a reader that lags (the recorder): sim_node waits for every
  reader's acknowledgement once per ``ack_every_ticks`` (<= the depth), so nothing is ever
  overwritten unread, and waiting that seldom costs ~1 % instead of ~45 % (every 25 ticks with a
  depth of 50). Transient-local, because a volatile reader drops what a writer sends before the
  reader itself has discovered the writer (the recorder lost the first ~40 joint states of a run
  that way); a restarted controller gets up to the depth of old ticks at once, which it answers
  and the simulator ignores (they are counted as old answers). sim_node also re-sends the joint
  state it waits on every 0.5 s.
- ``DISTURBANCE``: reliable but volatile: a push must never be re-delivered to a late joiner.
  Its answer, the ``DISTURBANCE_OUTCOME`` events, are ``EVENTS`` (a sender that matched late still
  gets the answer to its request).
  The simulator reads it with ``DISTURBANCE_READER`` (KEEP_ALL): with a history of 10 a flood of
  pushes was dropped unseen beyond the tenth; now every push that arrives is applied or rejected
  and counted, and a publisher faster than the simulator is held back by its own history (a
  KEEP_ALL publisher's ``publish`` fails when the simulator lags; a KEEP_LAST one overwrites its
  own oldest unsent pushes).
- ``CLOCK`` and ``MARKERS``: reliable, volatile, last ``LOCKSTEP_DEPTH`` (acknowledged like the
  joint states; they match reliable and best-effort readers, which keep their own depth).
- ``DIAGNOSTICS``: reliable, volatile, shallow (viewers want the latest).
- ``PROGRESS`` (the recorder's ``recorded_clock``): reliable, transient-local, last 1 - only the
  newest matters, and a sim that starts after the recorder's first ("ready") report still gets
  it; sim_node waits for it before walking and paces itself on it in lockstep. The recorder's
  ``matched_writers`` (how many writers its reader of each topic has matched) has the same QoS:
  sim_node walks only once they cover every writer of the nodes it waits for in its own graph.
"""

from __future__ import annotations

import importlib

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_parameter_events,
)


def _profile(depth: int, durability: DurabilityPolicy) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=durability,
    )


#: History of the per-tick topics: how far a reader may lag before the sim waits for it.
LOCKSTEP_DEPTH = 2000

EVENTS = _profile(10, DurabilityPolicy.TRANSIENT_LOCAL)
CONTROL = _profile(LOCKSTEP_DEPTH, DurabilityPolicy.TRANSIENT_LOCAL)
DISTURBANCE = _profile(10, DurabilityPolicy.VOLATILE)
#: how the nodes read ``EVENTS``: KEEP_ALL, so that a burst on an event topic (40 forged
#: mid-stances at once, #17) cannot push a real event out of a 10-deep queue before the node has
#: taken and judged each one; a flooding publisher is held back by the reader's resource limits.
#: History kind is not matched between writer and reader: the writers keep their last 10.
EVENTS_READER = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    depth=10,  # unused with KEEP_ALL
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
DISTURBANCE_READER = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    depth=1,  # unused with KEEP_ALL (the middleware's resource limits bound it)
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
CLOCK = _profile(LOCKSTEP_DEPTH, DurabilityPolicy.VOLATILE)
MARKERS = _profile(LOCKSTEP_DEPTH, DurabilityPolicy.VOLATILE)
DIAGNOSTICS = _profile(10, DurabilityPolicy.VOLATILE)
PROGRESS = _profile(1, DurabilityPolicy.TRANSIENT_LOCAL)
PARAMETER_EVENTS = qos_profile_parameter_events

# Topic names, relative to the node namespace (default /walker), except the absolute ones.
JOINT_STATES = "joint_states"
MID_STANCE = "mid_stance"
FOOT_STRIKE = "foot_strike"
CONTACT = "contact"
PUSH_OFF = "push_off"
FALL = "fall"
TERRAIN = "terrain"
MARKERS_TOPIC = "markers"
DISTURBANCE_TOPIC = "disturbance"
SLOPE_ESTIMATE = "slope_estimate"
GAIT_REFERENCE = "gait_reference"
STEP_COMMAND = "step_command"
HIP_TORQUE = "hip_torque"
DISTURBANCE_OUTCOME = "disturbance_outcome"
RUN_END = "run_end"
CLOCK_TOPIC = "/clock"
RECORDED_CLOCK = "recorded_clock"  # under the recorder node's name: /walker/recorder/recorded_clock
MATCHED_WRITERS = "matched_writers"  # under the recorder node's name, also never recorded
DIAGNOSTICS_TOPIC = "/diagnostics"
PARAMETER_EVENTS_TOPIC = "/parameter_events"

NAMESPACE = "/walker"


def _abs(topic: str) -> str:
    return topic if topic.startswith("/") else f"{NAMESPACE}/{topic}"


#: Every topic of the stack in the default namespace: absolute name -> (type, QoS its publishers
#: offer), the one list of them: the recorder subscribes to all of them from its start (a
#: short-lived publisher such as walker_push is recorded even if it comes and goes between two
#: discovery passes), walker_view serves the same, and the README's topic table lists them. (The
#: recorder's own ``recorded_clock`` is not in it: the recorder never records it.)
WALKER_TOPICS: dict[str, tuple[str, QoSProfile]] = {
    CLOCK_TOPIC: ("rosgraph_msgs/msg/Clock", CLOCK),
    _abs(JOINT_STATES): ("sensor_msgs/msg/JointState", CONTROL),
    _abs(MID_STANCE): ("walker_msgs/msg/MidStance", EVENTS),
    _abs(FOOT_STRIKE): ("walker_msgs/msg/FootStrike", EVENTS),
    _abs(CONTACT): ("walker_msgs/msg/Contact", EVENTS),
    _abs(PUSH_OFF): ("walker_msgs/msg/PushOff", EVENTS),
    _abs(FALL): ("walker_msgs/msg/Fall", EVENTS),
    _abs(TERRAIN): ("walker_msgs/msg/Terrain", EVENTS),
    _abs(MARKERS_TOPIC): ("visualization_msgs/msg/MarkerArray", MARKERS),
    _abs(SLOPE_ESTIMATE): ("walker_msgs/msg/SlopeEstimate", EVENTS),
    _abs(GAIT_REFERENCE): ("walker_msgs/msg/GaitReference", EVENTS),
    _abs(STEP_COMMAND): ("walker_msgs/msg/StepCommand", EVENTS),
    _abs(HIP_TORQUE): ("walker_msgs/msg/HipTorque", CONTROL),
    _abs(DISTURBANCE_TOPIC): ("walker_msgs/msg/Disturbance", DISTURBANCE),
    _abs(DISTURBANCE_OUTCOME): ("walker_msgs/msg/DisturbanceOutcome", EVENTS),
    _abs(RUN_END): ("walker_msgs/msg/RunEnd", EVENTS),
    DIAGNOSTICS_TOPIC: ("diagnostic_msgs/msg/DiagnosticArray", DIAGNOSTICS),
    # every node's parameter changes (rclpy's own QoS for them): the analysis takes the lambda
    # in force at each step from here
    PARAMETER_EVENTS_TOPIC: ("rcl_interfaces/msg/ParameterEvent", PARAMETER_EVENTS),
}


def msg_class(type_name: str):
    """The Python class of a message type ``pkg/msg/Type`` (imported on first use)."""
    pkg, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
