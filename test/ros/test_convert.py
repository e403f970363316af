"""ros/convert.py: every simulator event's time written in one place (event_msg), the header stamp
in s and ``time_dimensionless`` in units of sqrt(l/g), for the robot's time scale."""

from __future__ import annotations

import math

import pytest


@pytest.mark.parametrize("leg_length_m", [1.0, 0.37])
def test_an_events_stamp_is_its_dimensionless_time_in_seconds(leg_length_m):
    from walker_msgs.msg import DisturbanceOutcome, Fall, FootStrike, MidStance, Terrain

    from walker_ros.ros.convert import TimeScale, event_msg, time_to_ns

    ts = TimeScale(200.0, leg_length_m, 9.81)
    t = 61.6552
    seconds = t * math.sqrt(leg_length_m / 9.81)  # one unit of time is sqrt(l / g)
    for cls in (MidStance, FootStrike, Fall, DisturbanceOutcome, Terrain):
        msg = event_msg(ts, cls, t, step=7)
        assert msg.step == 7, cls
        assert time_to_ns(msg.header.stamp) == round(seconds * 1e9), cls
        if cls is Terrain:
            assert "time_dimensionless" not in cls.get_fields_and_field_types()
        else:
            assert msg.time_dimensionless == t, cls  # full precision, not the stamp's ns


def test_a_torque_sent_in_newton_metres_is_applied_as_walker_sim_applies_it():
    """sim_node divides HipTorque.effort (N m) by m g l; walker_sim applies ``as_applied``: the
    same float for any torque."""
    import numpy as np

    from walker_ros.core.sim.sensors import SiJoints

    si = SiJoints.of_robot(0.8, 9.81, 0.037)
    for tau in np.random.default_rng(1).normal(scale=5.0, size=2000):
        sent = si.torque_to_si(float(tau))  # the swing controller's HipTorque.effort
        assert si.torque_from_si(sent) == si.as_applied(float(tau))
        assert sent == pytest.approx(tau * 0.037 * 9.81 * 0.8, rel=1e-15)
