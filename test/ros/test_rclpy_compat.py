"""The private rclpy internals walker_ros relies on (walker_ros/ros/rclpy_compat.py), each
checked against the installed rclpy: these fail when rclpy changes a behaviour a patch relies on
(then fix the patch and set ``RCLPY_CHECKED`` to the new release)."""

from __future__ import annotations

import sys
import time
import warnings
from collections.abc import Iterator

import pytest

from walker_ros.ros import rclpy_compat


@pytest.fixture
def context() -> Iterator:
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(args=["compat_probe"], context=ctx)
    try:
        yield ctx
    finally:
        rclpy.shutdown(context=ctx)


def _parameter_event_stamps(monkeypatch) -> list[tuple[str, int]]:
    """(parameter name, stamp in ns) of every ParameterEvent published from now on."""
    import rclpy.publisher
    from rcl_interfaces.msg import ParameterEvent

    stamps: list[tuple[str, int]] = []
    publish = rclpy.publisher.Publisher.publish

    def spy(self, msg):
        if isinstance(msg, ParameterEvent):
            names = [p.name for p in msg.new_parameters] + [p.name for p in msg.changed_parameters]
            stamps.extend((n, msg.stamp.sec * 10**9 + msg.stamp.nanosec) for n in names)
        return publish(self, msg)

    monkeypatch.setattr(rclpy.publisher.Publisher, "publish", spy)
    return stamps


def test_the_version_is_read_and_the_checked_one_is_named():
    from importlib import metadata

    version = rclpy_compat.rclpy_version()
    assert version == metadata.version("ros-rclpy")
    assert rclpy_compat.RCLPY_CHECKED.count(".") == 2
    if version != rclpy_compat.RCLPY_CHECKED:  # the other tests here say whether that matters
        warnings.warn(
            f"rclpy {version} installed, the patches were checked against "
            f"{rclpy_compat.RCLPY_CHECKED}",
            stacklevel=1,
        )


def test_patch_1_node_init_assigns_its_clock_once_before_its_first_parameter_event(
    context, monkeypatch
):
    """``Node.__init__`` sets ``self._clock`` once, before declaring ``use_sim_time`` (the first
    parameter event), and ``get_clock()`` is that clock: a SimTimeNode stamps every parameter
    event in sim time (0: no sim time yet), where a plain rclpy node stamps its first one
    (use_sim_time's) in wall time."""
    from rclpy.clock import ROSClock
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    stamps = _parameter_event_stamps(monkeypatch)
    assigned: list = []

    class Probe(rclpy_compat.SimTimeNode):
        @property
        def _clock(self):
            return rclpy_compat.SimTimeNode._clock.fget(self)

        @_clock.setter
        def _clock(self, clock) -> None:
            assigned.append((clock, len(stamps)))
            rclpy_compat.SimTimeNode._clock.fset(self, clock)

    # use_sim_time true: the time source keeps ROS time on (false would turn it off at once)
    on = [Parameter("use_sim_time", value=True)]
    node = Probe("compat_clock_probe", context=context, parameter_overrides=on)
    try:
        assert len(assigned) == 1, "rclpy assigned the node's clock more than once"
        clock, events_before = assigned[0]
        assert isinstance(clock, ROSClock) and node.get_clock() is clock
        assert events_before == 0, "a parameter event was published before the clock was set"
        assert {"use_sim_time", "start_type_description_service"} <= {n for n, _ in stamps}
        assert all(ns == 0 for _, ns in stamps), stamps
    finally:
        node.destroy_node()
    stamps.clear()
    plain = Node("compat_plain_probe", context=context, parameter_overrides=on)
    try:
        wall = time.time_ns()
        # without the patch the first event, use_sim_time's, is stamped in wall time
        assert stamps[0][0] == "use_sim_time" and abs(stamps[0][1] - wall) < 60 * 10**9, stamps
    finally:
        plain.destroy_node()


def test_patch_2_the_time_source_switches_ros_time_through_the_clock_instance():
    """``Clock._set_ros_time_is_active`` turns ROS time on, and rclpy's TimeSource calls it on the
    clock instance (so ``keep_ros_time_active`` can hold a clock on ROS time)."""
    from rclpy.clock import ROSClock
    from rclpy.time_source import TimeSource

    clock = ROSClock()
    assert not clock.ros_time_is_active
    rclpy_compat.activate_ros_time(clock)
    assert clock.ros_time_is_active and clock.now().nanoseconds == 0
    TimeSource().attach_clock(clock)  # a time source without sim time switches it off...
    assert not clock.ros_time_is_active
    kept = ROSClock()
    rclpy_compat.activate_ros_time(kept)
    rclpy_compat.keep_ros_time_active(kept)
    source = TimeSource()
    source.attach_clock(kept)  # ... but not a kept one
    source.ros_time_is_active = False
    assert kept.ros_time_is_active


def test_patch_2_a_node_that_sets_its_own_sim_time_keeps_it_with_use_sim_time_false(context):
    from rclpy.parameter import Parameter
    from rclpy.time import Time

    class OwnTime(rclpy_compat.SimTimeNode):
        USE_SIM_TIME = None

    node = OwnTime(
        "compat_own_time",
        context=context,
        parameter_overrides=[Parameter("use_sim_time", value=False)],
    )
    try:
        node.set_parameters([Parameter("use_sim_time", value=False)])
        clock = node.get_clock()
        assert clock.ros_time_is_active
        clock.set_ros_time_override(Time(nanoseconds=1234))
        assert clock.now().nanoseconds == 1234
    finally:
        node.destroy_node()


def test_patch_3_the_given_parameter_values_are_read_and_replaced_before_declaring(context):
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    node = Node(
        "compat_params",
        context=context,
        cli_args=["--ros-args", "-p", "rate:=2", "-p", "name:=x"],
        use_global_arguments=False,
        parameter_overrides=[Parameter("given", value=True)],
    )
    try:
        given = rclpy_compat.parameter_overrides(node)
        assert given["rate"].value == 2 and given["rate"].type_ == Parameter.Type.INTEGER
        assert given["name"].value == "x" and given["given"].value is True
        given.clear()  # a copy
        assert "rate" in rclpy_compat.parameter_overrides(node)
        # the checked value (an int given for a double, converted) is what gets declared
        rclpy_compat.set_parameter_override(node, Parameter("rate", Parameter.Type.DOUBLE, 2.0))
        declared = node.declare_parameter("rate", 0.5)
        assert declared.value == 2.0 and isinstance(declared.value, float)
        assert node.declare_parameter("absent", 0.5).value == 0.5
    finally:
        node.destroy_node()


def test_patch_4_rclpys_clock_reader_is_found_and_its_callback_can_be_replaced(context):
    """``Node._time_source._clock_sub`` is the /clock subscription of a node with use_sim_time
    true, and the executor calls whatever its ``callback`` is when a message arrives."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock

    plain = Node("compat_no_sim_time", context=context)
    sim = Node(
        "compat_sim_time",
        context=context,
        parameter_overrides=[Parameter("use_sim_time", value=True)],
    )
    talker = Node("compat_clock_talker", context=context)
    executor = SingleThreadedExecutor(context=context)
    try:
        assert rclpy_compat.clock_subscription(plain) is None
        sub = rclpy_compat.clock_subscription(sim)
        assert sub is not None and sub.topic_name == "/clock"
        seen: list[int] = []
        inner = sub.callback
        sub.callback = lambda msg: (seen.append(msg.clock.sec), inner(msg))
        pub = talker.create_publisher(Clock, "/clock", 10)
        for node in (sim, talker):
            executor.add_node(node)
        deadline = time.monotonic() + 20.0
        msg = Clock()
        msg.clock.sec = 7
        while not seen and time.monotonic() < deadline:
            pub.publish(msg)
            executor.spin_once(timeout_sec=0.1)
        assert seen and seen[0] == 7
        assert sim.get_clock().now().nanoseconds == 7 * 10**9  # rclpy's own reader still ran
    finally:
        executor.shutdown()
        for node in (plain, sim, talker):
            node.destroy_node()


def _log_spy(monkeypatch) -> list[tuple]:
    """Every call of rclpy's C log function from now on: (severity, name, message, function,
    file, line)."""
    from rclpy.impl.implementation_singleton import rclpy_implementation

    calls: list[tuple] = []
    write = rclpy_implementation.rclpy_logging_rcutils_log

    def spy(*args):
        calls.append(args)
        return write(*args)

    monkeypatch.setattr(rclpy_implementation, "rclpy_logging_rcutils_log", spy)
    return calls


def test_patch_5_rclpys_log_call_is_the_c_function_fastlogger_calls_with_the_same_arguments(
    context, monkeypatch
):
    """rclpy's logger ends in ``rclpy_logging_rcutils_log(severity, name, message, function,
    file, line)``; FastLogger calls it with the same arguments for the same call site."""
    import os

    from rclpy.node import Node

    calls = _log_spy(monkeypatch)
    node = Node("compat_log_probe", context=context)
    try:
        inner = node.get_logger()
        fast = rclpy_compat.FastLogger(inner)
        for logger in (inner, fast):  # one line: the same call site for both
            logger.warning(f"probe {len(calls)}")
        assert len(calls) == 2
        (
            (sev_r, name_r, msg_r, fn_r, file_r, line_r),
            (sev_f, name_f, msg_f, fn_f, file_f, line_f),
        ) = calls
        assert (int(sev_r), name_r, fn_r, line_r) == (int(sev_f), name_f, fn_f, line_f)
        assert (msg_r, msg_f) == ("probe 0", "probe 1")
        assert os.path.abspath(file_r) == os.path.abspath(file_f) == os.path.abspath(__file__)
        assert fn_f == sys._getframe().f_code.co_name  # this test
    finally:
        node.destroy_node()


def test_fastlogger_throttles_per_call_site_skips_disabled_severities_and_leaves_once_to_rclpy(
    context, monkeypatch
):
    import os

    from rclpy.logging import LoggingSeverity
    from rclpy.node import Node

    calls = _log_spy(monkeypatch)
    node = Node("compat_log_throttle", context=context)
    try:
        fast = rclpy_compat.FastLogger(node.get_logger())
        clock = [100.0]
        monkeypatch.setattr(rclpy_compat.time, "monotonic", lambda: clock[0])
        for i in range(6):  # one site: written at 100.0, 102.0 and 104.0
            fast.info(f"a {i}", throttle_duration_sec=2.0)
            clock[0] += 1.0
        clock[0] = 100.0
        fast.info("b", throttle_duration_sec=2.0)  # another site: its own throttle
        assert [c[2] for c in calls] == ["a 0", "a 2", "a 4", "b"]
        calls.clear()
        node.get_logger().set_level(LoggingSeverity.WARN)
        assert fast.info("not written") is False and calls == []
        assert fast.error("written") is True and [c[2] for c in calls] == ["written"]
        calls.clear()
        for _ in range(3):  # rclpy's filter, rclpy's logger: each call site its own
            fast.error("once", once=True)
            fast.fatal("once more", once=True)
        assert [c[2] for c in calls] == ["once", "once more"]
        (_, _, _, fn_a, file_a, line_a), (_, _, _, fn_b, file_b, line_b) = calls
        assert fn_a == fn_b == sys._getframe().f_code.co_name and line_b == line_a + 1
        assert os.path.abspath(file_a) == os.path.abspath(file_b) == os.path.abspath(__file__)
    finally:
        node.destroy_node()
