"""walker_ros.cdr: the fixed-layout bytes of the per-tick messages against rclpy's own
serialization."""

from __future__ import annotations

import math

import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from walker_msgs.msg import HipTorque

from walker_ros import cdr
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.core.sim.sensors import SiJoints
from walker_ros.ros.convert import (
    JOINT_STATE_CDR,
    joint_state_bytes,
    joint_state_msg,
    ns_to_time,
    walker_state_from_joint_state_cdr,
)

STAMPS = [0, 5_000_000, 1_234_567_891_234, 2**31 * 1_000_000_000 - 1]
SI = SiJoints.of_robot(1.0, 9.81, 0.01)


@pytest.mark.parametrize("ns", STAMPS)
def test_joint_state_bytes_are_rclpys(ns):
    s = WalkerState(0.1234, -0.3456, -0.25, 1.5e-3)
    mine = joint_state_bytes(ns, s, -0.75, SI)
    ref = serialize_message(joint_state_msg(ns_to_time(ns), s, -0.75, SI))
    assert deserialize_message(mine, JointState) == deserialize_message(ref, JointState)
    assert JOINT_STATE_CDR.unpack(ref) == JOINT_STATE_CDR.unpack(mine)
    got_ns, got = walker_state_from_joint_state_cdr(JOINT_STATE_CDR.unpack(ref), SI)
    assert (got_ns, got) == (ns, SI.as_read(s))


def test_joint_states_are_si_and_read_back_as_the_in_process_loop_reads_them():
    """REP 103: rad, rad/s and N m. Rates in sqrt(g/l) times sqrt(g/l) [1/s]; the hip torque in
    m g l times m g l [N m] (here l = 0.8 m, g = 9.81, m = 0.05 kg, computed independently)."""
    import random

    si = SiJoints.of_robot(0.8, 9.81, 0.05)
    rng = random.Random(3)
    for _ in range(2000):
        s = WalkerState(*(rng.uniform(-1, 1) for _ in range(4)))
        tau = rng.uniform(-2, 2)
        msg = deserialize_message(joint_state_bytes(7, s, tau, si), JointState)
        assert msg.position.tolist() == [s.theta, s.phi]
        w = math.sqrt(9.81 / 0.8)
        assert msg.velocity.tolist() == pytest.approx([s.theta_dot * w, s.phi_dot * w], rel=1e-15)
        assert msg.effort.tolist() == pytest.approx([0.0, tau * 0.05 * 9.81 * 0.8], rel=1e-15)
        _, back = walker_state_from_joint_state_cdr(JOINT_STATE_CDR.unpack(msg_bytes(msg)), si)
        assert back == si.as_read(s)  # bit for bit what walker_sim's swing controller gets
        for a, b in ((back.theta_dot, s.theta_dot), (back.phi_dot, s.phi_dot)):
            assert abs(a - b) <= 2 * math.ulp(b)


def msg_bytes(msg) -> bytes:
    return serialize_message(msg)


@pytest.mark.parametrize("ns", STAMPS)
def test_clock_and_hip_torque_bytes_are_rclpys(ns):
    st = ns_to_time(ns)
    assert deserialize_message(cdr.CLOCK.pack(st.sec, st.nanosec), Clock) == Clock(clock=st)
    for tick, step, active, effort in [(0, -1, False, 0.0), (2**40 + 7, 123, True, -1.25e-3)]:
        ref = HipTorque(tick=tick, step=step, swing_active=active, effort=effort)
        ref.header.stamp = st
        mine = cdr.HIP_TORQUE.pack(st.sec, st.nanosec, tick, step, active, effort)
        assert deserialize_message(mine, HipTorque) == ref
        # rclpy leaves junk in the alignment padding; the reader ignores padding
        assert cdr.HIP_TORQUE.unpack(serialize_message(ref)) == (
            st.sec,
            st.nanosec,
            tick,
            step,
            active,
            effort,
        )


def test_other_shapes_are_left_to_the_general_decoder():
    st = ns_to_time(10)
    other_names = JointState(name=["hip", "stance_leg"], position=[0.0] * 2, velocity=[0.0] * 2)
    no_effort = JointState(name=["stance_leg", "hip"], position=[0.0] * 2, velocity=[0.0] * 2)
    framed = HipTorque(tick=1, step=0, swing_active=True, effort=0.5)
    framed.header.frame_id = "base"
    for msg in (other_names, no_effort):
        msg.header.stamp = st
        assert JOINT_STATE_CDR.unpack(serialize_message(msg)) is None
    assert cdr.HIP_TORQUE.unpack(serialize_message(framed)) is None
    assert JOINT_STATE_CDR.unpack(b"\x00\x01\x00\x00garbage") is None
    assert JOINT_STATE_CDR.unpack(b"") is None


def test_non_finite_joint_values_are_rejected():
    bad = joint_state_bytes(0, WalkerState(math.nan, -0.3, 0.1, 0.0), 0.0, SI)
    with pytest.raises(ValueError, match="non-finite"):
        walker_state_from_joint_state_cdr(JOINT_STATE_CDR.unpack(bad), SI)


def test_unpack_many_is_unpack_of_each_message_in_order():
    """The batch reader (the analysis' joint states) against ``unpack`` one by one, over a mix
    of the sim's bytes, rclpy's (junk in the padding), other shapes, truncated and foreign bytes
    and one whose fixed byte (the frame) differs at the same length."""
    import random

    rng = random.Random(5)
    blobs = []
    for i in range(400):
        s = WalkerState(*(rng.uniform(-1, 1) for _ in range(4)))
        ns = rng.choice(STAMPS)
        good = joint_state_bytes(ns, s, rng.uniform(-1, 1), SI)
        kind = i % 8
        if kind == 0:
            good = serialize_message(joint_state_msg(ns_to_time(ns), s, 0.25, SI))
        elif kind == 1:
            good = good[:-3]
        elif kind == 2:
            good = good.replace(b"slope", b"slopf")  # same length, another frame
        elif kind == 3:
            good = b"\x00\x01\x00\x00" + bytes(rng.randrange(256) for _ in range(len(good) - 4))
        elif kind == 4:
            good = b""
        blobs.append(good)
    values, ok = cdr.JOINT_STATE.unpack_many(blobs)
    each = [cdr.JOINT_STATE.unpack(b) for b in blobs]
    assert ok.tolist() == [v is not None for v in each]
    assert 0 < ok.sum() < len(blobs)
    got = [tuple(rec.item()) for rec in values]
    assert got == [v for v in each if v is not None]
    none, ok0 = cdr.JOINT_STATE.unpack_many([])
    assert len(none) == 0 and len(ok0) == 0
