"""One foot mass (#22): walker_analyze's physical numbers are for the robot of the run - the bag's
sim parameters foot_mass_kg, leg_length_m and gravity_m_s2 - so the report's peak hip torque is the
bag's peak hip effort (N m), whatever the foot mass; not a fixed robot of the report's own."""

from __future__ import annotations

import math

import numpy as np
import pytest

RATE_HZ = 200.0
TICKS_PER_STEP = 100
STEPS = 4  # mid-stances 0 .. 3


def write_bag(bag, foot_mass_kg: float, leg_length_m: float, gravity_m_s2: float) -> np.ndarray:
    """Mid-stances every TICKS_PER_STEP ticks and a joint state per tick whose hip effort (N m)
    varies; the sim's parameters recorded as the recorder does. Returns the efforts by tick."""
    from rclpy.serialization import serialize_message
    from walker_msgs.msg import MidStance

    from walker_ros import cdr
    from walker_ros.bag.metadata import qos_dict
    from walker_ros.bag.writer import BagWriter

    w = BagWriter(bag)
    q = [qos_dict("reliable", "volatile", 10)]
    w.add_topic("/walker/mid_stance", "walker_msgs/msg/MidStance", q)
    w.add_topic("/walker/joint_states", "sensor_msgs/msg/JointState", q)
    w.add_metadata(
        "parameters:/walker/sim",
        {
            "control_rate_hz": repr(RATE_HZ),
            "foot_mass_kg": repr(foot_mass_kg),
            "leg_length_m": repr(leg_length_m),
            "gravity_m_s2": repr(gravity_m_s2),
        },
    )
    dt = math.sqrt(gravity_m_s2 / leg_length_m) / RATE_HZ  # one tick in units of sqrt(l/g)
    ticks = (STEPS - 1) * TICKS_PER_STEP + 1
    effort = 0.3 * foot_mass_kg * np.sin(np.arange(ticks) / 7.0) * (1 + np.arange(ticks) / ticks)
    for k in range(ticks):
        ns = round(k * 1e9 / RATE_HZ)
        sec, nsec = divmod(ns, 1_000_000_000)
        js = cdr.JOINT_STATE.pack(sec, nsec, 0.1, -0.2, -0.3, 0.4, 0.0, float(effort[k]))
        w.write("/walker/joint_states", 2 * k + 1, js)
        if k % TICKS_PER_STEP == 0:
            mid = MidStance(step=k // TICKS_PER_STEP, tick=k, time_dimensionless=k * dt)
            mid.header.stamp.sec, mid.header.stamp.nanosec = sec, nsec
            w.write("/walker/mid_stance", 2 * k + 2, serialize_message(mid))
    w.close()
    return effort


@pytest.mark.parametrize(
    ("foot_mass_kg", "leg_length_m", "gravity_m_s2"), [(0.01, 1.0, 9.81), (0.37, 0.8, 9.7)]
)
def test_the_reports_peak_hip_torque_is_the_bags_peak_hip_effort(
    tmp_path, foot_mass_kg, leg_length_m, gravity_m_s2
):
    from walker_ros.analysis.report import actuator_table
    from walker_ros.analysis.run_data import load_run

    effort = write_bag(tmp_path / "bag", foot_mass_kg, leg_length_m, gravity_m_s2)
    units, rows = actuator_table(load_run(tmp_path / "bag"))
    assert units["foot_mass_kg"] == foot_mass_kg
    assert units["torque_N_m"] == pytest.approx(foot_mass_kg * gravity_m_s2 * leg_length_m)
    assert len(rows) == STEPS - 1
    for r in rows:
        # tick i's torque, applied from tick i to i + 1, is what the joint state of i + 1 carries
        k0 = r["step"] * TICKS_PER_STEP
        peak = np.abs(effort[k0 + 1 : k0 + TICKS_PER_STEP + 1]).max()
        assert r["peak_torque_N_m"] == pytest.approx(peak, rel=1e-12), r
    assert max(r["peak_torque_N_m"] for r in rows) == pytest.approx(np.abs(effort).max(), 1e-12)


def test_walker_sims_robot_is_the_sim_nodes_default():
    """walker_sim's run (no bag) is reported for the robot a stack run has by default."""
    from walker_ros.core.sim.closed_loop import LoopConfig, robot_of
    from walker_ros.ros import node_params

    sim = {s.name: s.default for s in node_params.SIM}
    swing = {s.name: s.default for s in node_params.SWING_CONTROLLER}
    robot = robot_of(LoopConfig())
    assert robot == {k: sim[k] for k in robot} == {k: swing[k] for k in robot}
