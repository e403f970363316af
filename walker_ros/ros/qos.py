"""The QoS of every walker topic, chosen on purpose and in one place.

- ``EVENTS`` (mid-stance, strike, fall, terrain, slope estimate, gait reference, step command):
  reliable, transient-local, last 10. Nothing may be lost in lockstep, and a node that joins late
  or is restarted gets the recent events and can resume; every consumer matches events by step,
  so a replayed old one is ignored.
- ``CONTROL`` (joint states, hip torque): reliable, transient-local, last 50 - a restarted
  controller sees the latest joint state at once and answers it, which restarts the lockstep.
- ``DISTURBANCE``: reliable but volatile: a push must never be re-delivered to a late joiner.
- ``CLOCK``: reliable, volatile, last 50 (matches reliable and best-effort /clock readers; the
  depth lets the recorder lag a little without a loss).
- ``MARKERS`` and ``DIAGNOSTICS``: reliable, volatile, shallow (viewers want the latest).
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy


def _profile(depth: int, durability: DurabilityPolicy) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=durability,
    )


EVENTS = _profile(10, DurabilityPolicy.TRANSIENT_LOCAL)
CONTROL = _profile(50, DurabilityPolicy.TRANSIENT_LOCAL)
DISTURBANCE = _profile(10, DurabilityPolicy.VOLATILE)
CLOCK = _profile(50, DurabilityPolicy.VOLATILE)
MARKERS = _profile(10, DurabilityPolicy.VOLATILE)
DIAGNOSTICS = _profile(10, DurabilityPolicy.VOLATILE)

# Topic names, relative to the node namespace (default /walker), except the absolute ones.
JOINT_STATES = "joint_states"
MID_STANCE = "mid_stance"
FOOT_STRIKE = "foot_strike"
FALL = "fall"
TERRAIN = "terrain"
MARKERS_TOPIC = "markers"
DISTURBANCE_TOPIC = "disturbance"
SLOPE_ESTIMATE = "slope_estimate"
GAIT_REFERENCE = "gait_reference"
STEP_COMMAND = "step_command"
HIP_TORQUE = "hip_torque"
CLOCK_TOPIC = "/clock"
DIAGNOSTICS_TOPIC = "/diagnostics"
