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
    a = _ticks_from_joint_states([np.array(rows)], rate, si)
    # the copy arrives in a later block of decoded joint states
    b = _ticks_from_joint_states([np.array(with_dup[:3]), np.array(with_dup[3:])], rate, si)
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


def test_joint_states_of_any_layout_are_read_in_their_order_and_foreign_bytes_counted(
    tmp_path, monkeypatch
):
    """The sim's joint-state bytes are decoded in batches, any other JointState (another frame, a
    republished bag) one by one: the ticks come out in the order recorded, across batch
    boundaries, and bytes that are no JointState are skipped and counted."""
    from rclpy.serialization import serialize_message
    from walker_msgs.msg import MidStance

    from walker_ros import cdr
    from walker_ros.analysis import run_data
    from walker_ros.bag.metadata import qos_dict
    from walker_ros.bag.writer import BagWriter
    from walker_ros.core.dynamics.state import WalkerState
    from walker_ros.core.sim.sensors import SiJoints
    from walker_ros.ros.convert import joint_state_msg, ns_to_time

    monkeypatch.setattr(run_data, "_JS_BATCH", 7)  # several batches, each with both kinds
    si = SiJoints.of_robot(1.0, 9.81, 0.01)
    w = BagWriter(tmp_path / "bag")
    q = [qos_dict("reliable", "volatile", 10)]
    w.add_topic("/walker/mid_stance", "walker_msgs/msg/MidStance", q)
    w.add_topic("/walker/joint_states", "sensor_msgs/msg/JointState", q)
    w.write("/walker/mid_stance", 1, serialize_message(MidStance(step=0)))
    thetas = []
    for k in range(40):
        ns = k * 5_000_000
        s = WalkerState(0.01 * k, 0.0, -0.2, 0.0)
        if k % 10 == 9:  # not a JointState at all
            data = b"\x00\x01\x00\x00" + b"\xff" * 5
        elif k % 3 == 1:  # another frame: the general decoder
            msg = joint_state_msg(ns_to_time(ns), s, 0.0, si)
            msg.header.frame_id = "base_link"
            data = serialize_message(msg)
        else:
            data = cdr.JOINT_STATE.pack(*divmod(ns, 1_000_000_000), s.theta, s.phi, 0, 0, 0, 0)
        if k % 10 != 9:
            thetas.append(s.theta)
        w.write("/walker/joint_states", ns + 2, data)
    w.close()
    run = run_data.load_run(tmp_path / "bag")
    assert run.ticks.theta.tolist() == thetas
    assert run.ticks.tick.tolist() == [round(t * 100) for t in thetas]
    assert any("skipped 4 message(s) on /walker/joint_states" in m for m in run.warnings)


# -- the lambda of each step: from its step command (walker_msgs/StepCommand.dclf_lambda) -------
STEP_COMMAND = "walker_msgs/msg/StepCommand"


def _old_step_command(msg) -> bytes:
    """``msg``'s CDR as a StepCommand from before ``dclf_lambda`` (the field removed): the field
    is a float64 between float64s, so the bytes after it keep their alignment."""
    import struct

    from rclpy.serialization import serialize_message

    marker = 0.123456789012345
    raw = serialize_message(type(msg)(**{**_fields(msg), "dclf_lambda": marker}))
    at = raw.index(struct.pack("<d", marker))
    assert raw.count(struct.pack("<d", marker)) == 1
    return raw[:at] + raw[at + 8 :]


def _fields(msg) -> dict:
    return {f: getattr(msg, f) for f in msg.get_fields_and_field_types()}


def _lambda_bag(path, carried: bool):
    """Steps 0-3 of a bag whose scenario says lambda 0.6; the DCLF node's /parameter_events say
    0.2 from before step 2's command, and the commands carry 0.6, 0.6, 0.4 (``carried``) or, as
    recorded before the field existed, nothing."""
    from rcl_interfaces.msg import Parameter, ParameterEvent, ParameterValue
    from rclpy.serialization import serialize_message
    from walker_msgs.msg import MidStance, StepCommand

    from walker_ros.bag.metadata import qos_dict
    from walker_ros.bag.schema import message_definition
    from walker_ros.bag.writer import BagWriter

    w = BagWriter(path)
    if not carried:  # the schema as it was: no dclf_lambda line
        text = "\n".join(
            ln for ln in message_definition(STEP_COMMAND).splitlines() if "dclf_lambda" not in ln
        )
        w._schemas[STEP_COMMAND] = w._w.register_schema(STEP_COMMAND, "ros2msg", text.encode())
    q = [qos_dict("reliable", "x", 1)]
    w.add_topic("/walker/mid_stance", "walker_msgs/msg/MidStance", q)
    w.add_topic("/walker/step_command", STEP_COMMAND, q)
    w.add_topic("/parameter_events", "rcl_interfaces/msg/ParameterEvent", q)
    scenario = b"name: t\nsteps: 3\nslope: 0.009\nlambda: 0.6\n"
    w.add_attachment("scenario.yaml", "application/yaml", scenario, 1)
    t = 1
    for k, lam in enumerate((0.6, 0.6, 0.4)):
        w.write("/walker/mid_stance", t, serialize_message(MidStance(step=k, time=float(k))))
        if k == 2:
            value = ParameterValue(type=3, double_value=0.2)
            event = ParameterEvent(
                node="/walker/dclf_controller",
                changed_parameters=[Parameter(name="lambda", value=value)],
            )
            w.write("/parameter_events", t + 1, serialize_message(event))
        cmd = StepCommand(step=k, phi_strike=-0.4, dclf_lambda=lam, v_k=float("nan"))
        data = serialize_message(cmd) if carried else _old_step_command(cmd)
        w.write("/walker/step_command", t + 2, data)
        t += 10
    w.write("/walker/mid_stance", t, serialize_message(MidStance(step=3, time=3.0)))
    w.close()


def test_each_step_takes_the_lambda_its_command_carries(tmp_path):
    from walker_ros.analysis.run_data import load_run

    _lambda_bag(tmp_path / "bag", carried=True)
    run = load_run(tmp_path / "bag")
    by_step = {r.step: r.dclf_lambda for r in run.rows if not math.isnan(r.dclf_lambda)}
    assert by_step == {0: 0.6, 1: 0.6, 2: 0.4}  # the commands', not the parameter events' 0.2
    assert run.summary["lambda_changes"] == [{"step": 2, "lambda": 0.4}]


def test_a_bag_from_before_the_field_takes_lambda_from_the_parameter_events(tmp_path):
    from walker_ros.analysis.run_data import load_run

    _lambda_bag(tmp_path / "bag", carried=False)
    run = load_run(tmp_path / "bag")
    assert not any("skipped" in w for w in run.warnings), run.warnings  # decoded with its schema
    by_step = {r.step: r.dclf_lambda for r in run.rows if not math.isnan(r.dclf_lambda)}
    assert by_step == {0: 0.6, 1: 0.6, 2: 0.2}
    assert [r.phi_command for r in run.rows[:3]] == [-0.4] * 3  # the old layout read right


def test_reading_a_bag_leaves_the_garbage_collector_as_it_found_it(tmp_path):
    """The collector is paused while a bag is read; afterwards it is on again if it was on, off
    if it was off, also when the bag is refused."""
    import gc

    from walker_ros.analysis.run_data import RunDataError, load_run
    from walker_ros.bag.metadata import qos_dict
    from walker_ros.bag.writer import BagWriter

    w = BagWriter(tmp_path / "bag")
    w.add_topic("/clock", "rosgraph_msgs/msg/Clock", [qos_dict("reliable", "volatile", 1)])
    w.close()  # no mid-stance: refused
    was = gc.isenabled()
    try:
        for enabled in (True, False):
            (gc.enable if enabled else gc.disable)()
            with pytest.raises(RunDataError, match="no /walker/mid_stance"):
                load_run(tmp_path / "bag")
            assert gc.isenabled() is enabled
    finally:
        (gc.enable if was else gc.disable)()
