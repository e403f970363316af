"""Reading a bag into run data: duplicate joint states (re-sent by the sim) are counted once."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest


def rows(path):
    return list(csv.DictReader((path / "steps.csv").open()))


def test_re_sent_joint_states_are_counted_once():
    """sim_node re-sends the joint state it waits on when a controller restarts; the tick table
    keeps the first copy, and each tick keeps the torque of the tick that followed it."""
    from walker_ros.analysis.run_data import _ticks_from_joint_states
    from walker_ros.core.sim.sensors import SiJoints

    rate = 200.0
    ns = [round(k * 1e9 / rate) for k in range(4)]
    rows = [(t, 0.1 * k, -0.3, 0.2, -0.1, 0.5 * k) for k, t in enumerate(ns)]
    with_dup = [*rows[:3], rows[2], *rows[3:]]
    si = SiJoints.of_robot(1.0, 9.81, 0.01)
    a = _ticks_from_joint_states(rows, rate, si)
    b = _ticks_from_joint_states(with_dup, rate, si)
    assert b.tick.tolist() == [0.0, 1.0, 2.0, 3.0]
    # the joint states are SI (rad/s, N m); the ticks are in the core's units
    assert a.theta_dot.tolist() == pytest.approx([0.2 / math.sqrt(9.81)] * 4, rel=1e-15)
    assert a.tau.tolist() == pytest.approx([0.5 * k / (0.01 * 9.81) for k in (1, 2, 3)] + [0.0])
    for field in ("tick", "time", "theta", "theta_dot", "phi", "phi_dot", "tau"):
        assert np.array_equal(getattr(a, field), getattr(b, field))


def test_an_alias_bomb_attached_to_a_bag_is_refused_with_a_warning(tmp_path):
    """walker_analyze parses the scenario attached to a bag; nine levels of nested aliases in its
    name used to expand to gigabytes there. Now the attachment is refused, the run is still read."""
    from rclpy.serialization import serialize_message
    from walker_msgs.msg import MidStance

    from walker_ros.analysis.run_data import load_run
    from walker_ros.bag.metadata import qos_dict
    from walker_ros.bag.writer import BagWriter

    bomb = "\n".join(
        ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
        + [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 9)]
        + ["name: *a8", "steps: 5"]
    ).encode()
    w = BagWriter(tmp_path / "bag")
    w.add_topic("/walker/mid_stance", "walker_msgs/msg/MidStance", [qos_dict("reliable", "x", 1)])
    w.add_attachment("scenario.yaml", "application/yaml", bomb, 1)
    for k in range(3):
        w.write(
            "/walker/mid_stance",
            k + 1,
            serialize_message(MidStance(step=k, time_dimensionless=float(k))),
        )
    w.close()
    run = load_run(tmp_path / "bag")
    assert [r.step for r in run.rows] == [0, 1, 2] and run.scenario is None
    assert any("aliases are not allowed" in w for w in run.warnings), run.warnings
