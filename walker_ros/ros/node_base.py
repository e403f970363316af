"""What every walker node shares: checked parameters, safe subscriptions, diagnostics, and a main
that exits cleanly on SIGINT/SIGTERM and with status 2 and a clear message on bad configuration."""

from __future__ import annotations

import importlib
import signal
import sys
import threading
import time
from collections import Counter
from collections.abc import Callable
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from rclpy.time import Time as RclTime

from walker_ros import cdr, exit_codes
from walker_ros.core.control.step_join import OutOfWindow, StepJoin, StepWindow
from walker_ros.ros import ownership, profile, qos
from walker_ros.ros.params import (
    EXIT_ON_RUN_END,
    SHARED,
    ConfigError,
    ParamSpec,
    command_line,
    declare_all,
    given_parameters,
    given_value,
    set_command_line,
)

EXIT_OK = exit_codes.OK
EXIT_CONFIG = exit_codes.BAD_INPUT


class CountingPublisher:
    """A publisher and the number of messages it sent, so a recording can be checked against it."""

    def __init__(self, pub, counters: Counter, prof: profile.Profile | None = None) -> None:
        self.pub = pub
        self.counters = counters
        self.key = f"published {pub.topic_name}"
        self.sent = 0
        if prof is not None:  # WALKER_ROS_PROFILE=1: the middleware's write, timed
            self._write = prof.timed("publish", pub.topic_name, pub.publish)
        else:
            self._write = pub.publish

    def publish(self, msg) -> None:
        self._write(msg)
        self.sent += 1
        self.counters[self.key] = self.sent

    def __getattr__(self, name: str):
        return getattr(self.pub, name)


class SimTimeNode(Node):
    """A node whose clock is ROS (sim) time from its very first stamp.

    rclpy's ``Node.__init__`` creates the node's clock and then declares ``use_sim_time``, which
    publishes a parameter event stamped by that clock - in wall time, before the time source has
    switched the clock to /clock. Here the clock is switched on (at sim time 0) the moment it is
    created, so every stamp a walker node makes is sim time; the time source then keeps it so
    (or turns it off if the node was started with ``use_sim_time: false``).
    """

    @property
    def _clock(self):
        return self.__dict__["_walker_clock"]

    @_clock.setter
    def _clock(self, clock) -> None:
        clock._set_ros_time_is_active(True)
        if getattr(type(self), "USE_SIM_TIME", True) is None:
            # a node that sets its own sim time (the simulator, the recorder) runs with
            # use_sim_time false, and the time source would switch its clock back to wall time
            # while rclpy declares its next parameter (measured: the simulator's
            # 'start_type_description_service' event stamped in wall time, in the bag)
            enable = clock._set_ros_time_is_active
            clock._set_ros_time_is_active = lambda _enabled: enable(True)
        self.__dict__["_walker_clock"] = clock


class WalkerNode(SimTimeNode):
    """Base of the walker nodes. Subclasses declare ``PARAMS`` and set ``exit_code`` to stop.

    A node is a component: it is built from its own arguments (``cli_args``: ``--ros-args``
    with ``--params-file``/``-p``, exactly what ``ros2 run`` would pass, or None for the process's
    command line) and can be added to any executor, alone in its process (``run_node``) or with
    other nodes of its run (``walker_ros.ros.container``).

    Every node's clock is sim time, and no node but the recorder reads /clock (#20: one more
    reader of every tick's /clock per node cost the loop): the simulator sets its clock to its
    current tick, the recorder to the last /clock it recorded, and every other node to the latest
    stamp of the owner-checked messages it has taken (``CLOCK_FROM_MESSAGES``) - the sim time of
    the event or tick it is answering. ``use_sim_time`` is false on every node and may not be
    changed while it runs (a wall-clock stamp beside sim-time ones would mix two time bases)."""

    PARAMS: tuple[ParamSpec, ...] = ()
    DIAGNOSTICS_PERIOD_S = 1.0
    #: Core modules with compiled code (or data computed once) this node runs: each one's
    #: ``prepare()`` loads it at start (imported only then: the recorder and the estimator do not
    #: need numba).
    COMPILED: tuple[str, ...] = ()

    #: None: ``use_sim_time`` false, the node's clock is sim time that it sets itself
    #: (``set_sim_time_ns``). Kept as a class attribute for nodes of one's own that want rclpy's
    #: /clock time source (True).
    USE_SIM_TIME: bool | None = None
    #: whether the clock follows the stamps of the messages the node takes (False: the node sets
    #: it itself - the simulator, the recorder)
    CLOCK_FROM_MESSAGES = True
    #: whether the node ends when the simulator ends its run (``exit_on_run_end``); False: the
    #: simulator, which is the one ending it
    FOLLOWS_RUN_END = True
    #: seconds a node keeps taking messages after the run ended, before it ends (the recorder:
    #: what is still queued)
    RUN_END_DRAIN_S = 0.25

    def __init__(
        self, name: str, namespace: str = "walker", cli_args: list[str] | None = None
    ) -> None:
        #: this node's arguments (``--ros-args ...``): its own when composed, else the process's
        self.node_args = list(cli_args) if cli_args is not None else command_line()
        given = given_parameters(self.node_args, f"/{namespace}/{name}")
        overrides = None
        if self.USE_SIM_TIME is None:
            overrides = [Parameter("use_sim_time", value=False)]
        elif "use_sim_time" not in given.own | given.wildcard:
            overrides = [Parameter("use_sim_time", value=self.USE_SIM_TIME)]
        extra: dict[str, Any] = {}
        if cli_args is not None:  # a component: its own arguments, not the container's
            extra = {"cli_args": list(cli_args), "use_global_arguments": False}
        super().__init__(name, namespace=namespace, parameter_overrides=overrides, **extra)
        self._sim_ns = 0
        if self.USE_SIM_TIME is None:  # a clock on sim time that the node sets itself
            self.get_clock()._set_ros_time_is_active(True)
            self.set_sim_time_ns(0)
            self.add_on_set_parameters_callback(self._fixed_use_sim_time)
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.exit_code: int | None = None
        names = {s.name for s in self.PARAMS}
        # Values a node takes from its scenario unless they are given (lambda, the reference
        # mode, the estimator's prior): the same file the simulator walks.
        self.scenario = None
        self.from_scenario: list[str] = []
        defaults: dict[str, Any] = {}
        # Given every such value (the launcher resolves the scenario once and hands them over:
        # ``node_params.scenario_values``), the node does not read the scenario file.
        if any(
            s.from_scenario is not None and given_value(self, s.name) is None for s in self.PARAMS
        ):
            from walker_ros.ros.paths import scenario_param

            spec = next(s for s in self.PARAMS if s.name == "scenario")
            value = given_value(self, "scenario")
            value = spec.check(value if value is not None else spec.default)
            self.scenario, _ = scenario_param(value)
            for s in self.PARAMS:
                if s.from_scenario is not None and given_value(self, s.name) is None:
                    defaults[s.name] = s.from_scenario(self.scenario)
                    self.from_scenario.append(s.name)
        # The time scale and the sensor noise are shared by the whole stack (config/walker.yaml,
        # section "/**"): every node has them.
        shared = [*SHARED, EXIT_ON_RUN_END] if self.FOLLOWS_RUN_END else SHARED
        self.p = declare_all(
            self, [*self.PARAMS, *(s for s in shared if s.name not in names)], defaults
        )
        self.rejected: Counter[str] = Counter()
        self.counters: Counter[str] = Counter()
        self.diag_level = DiagnosticStatus.OK
        self.diag_message = "ok"
        self._diag_pub = self.create_publisher(
            DiagnosticArray, qos.DIAGNOSTICS_TOPIC, qos.DIAGNOSTICS
        )
        self._diag_sent: tuple | None = None  # what the last diagnostics said
        self._diag_sent_at = 0.0
        self._diag_timer = self.wall_timer(self.DIAGNOSTICS_PERIOD_S, self._diagnostics_due)
        self._held: list[Callable[[], bool]] = []  # per owner check: decide its held messages
        self.match_guards: list[ownership.MatchGuard] = []
        #: WALKER_ROS_PROFILE=1: where this node's time goes (printed when it ends)
        self.profile: profile.Profile | None = profile.Profile() if profile.enabled() else None
        self._strangers_reported: set[tuple[str, str]] = set()
        self._held_timer = None
        self._guard_clock_subscription()
        self.run_end: tuple[int, str] | None = None  # (the sim's status, why) once it ended
        self.run_end_ticks: int | None = None  # the ticks the sim says it simulated
        if self.FOLLOWS_RUN_END:
            from walker_msgs.msg import RunEnd

            self.subscribe(RunEnd, qos.RUN_END, self._on_run_end, qos.EVENTS)
        for module in self.COMPILED:
            importlib.import_module(module).prepare()

    def _on_run_end(self, msg) -> None:
        if self.run_end is not None:
            return
        self.run_end = (int(msg.status), str(msg.reason)[:200])
        self.run_end_ticks = int(msg.ticks)
        if not self.p["exit_on_run_end"]:
            self.get_logger().info(
                f"the run ended ({self.run_end[1]}, status {self.run_end[0]}); staying "
                "(exit_on_run_end is false)"
            )
            return
        self.get_logger().info(
            f"the run ended ({self.run_end[1]}, status {self.run_end[0]}); ending this node"
        )
        timer = None

        def once() -> None:
            if timer is not None:
                timer.cancel()
            self.end_with_run()

        timer = self.wall_timer(self.RUN_END_DRAIN_S, once)

    def end_with_run(self) -> None:
        """The run has ended: end this node with status 0 (a node may end with its own)."""
        if self.exit_code is None:
            self.exit_code = EXIT_OK

    def _guard_clock_subscription(self) -> None:
        """rclpy's own /clock reader (``use_sim_time``) raises on a stamp it cannot represent (a
        negative second, found by test_node_fuzz.py), which ended the node: such a /clock is
        rejected and counted here instead, like any bad message."""
        sub = getattr(getattr(self, "_time_source", None), "_clock_sub", None)
        if sub is None:
            return
        inner = sub.callback

        def guarded(msg) -> None:
            c = msg.clock
            if c.sec < 0 or not 0 <= c.nanosec < 1_000_000_000:
                self.reject(qos.CLOCK_TOPIC, f"clock {c.sec} s {c.nanosec} ns is not a time")
                return
            try:
                inner(msg)
            except Exception as exc:
                self.handler_failed(qos.CLOCK_TOPIC, exc)

        sub.callback = guarded

    def set_sim_time_ns(self, ns: int) -> None:
        """``USE_SIM_TIME = None``: the node's clock (every stamp it makes: diagnostics,
        parameter events) reads this sim time until the next call."""
        self._sim_ns = ns
        self.get_clock().set_ros_time_override(RclTime(nanoseconds=ns))

    def _fixed_use_sim_time(self, params) -> SetParametersResult:
        for prm in params:
            if prm.name == "use_sim_time" and prm.value is not False:
                return SetParametersResult(
                    successful=False,
                    reason="use_sim_time is fixed (false): every walker node keeps sim time from "
                    "the stack's own stamps",
                )
        return SetParametersResult(successful=True)

    def wall_timer(self, period_s: float, callback: Callable[[], None]):
        """A timer on the steady clock: it runs whether or not /clock is being published (the
        nodes use sim time for stamps, but timeouts, flushing and diagnostics are wall-clock)."""
        return self.create_timer(period_s, callback, clock=self._steady)

    # -- output -------------------------------------------------------------------------------
    def publisher(self, msg_type, topic: str, profile) -> CountingPublisher:
        """A publisher that counts what it sent (reported on /diagnostics as 'published ...')."""
        pub = self.create_publisher(msg_type, topic, profile)
        return CountingPublisher(pub, self.counters, self.profile)

    # -- input --------------------------------------------------------------------------------
    def subscribe(
        self,
        msg_type,
        topic: str,
        callback: Callable[[Any], None],
        profile,
        fast: tuple[Callable[[bytes], tuple | None], Callable[[tuple], None]] | None = None,
        owner: str | None = None,
    ) -> None:
        """Subscribe to serialized bytes and deserialize here, so bytes that are not a valid
        ``msg_type`` are rejected and counted instead of stopping the node. ``fast`` is an optional
        (reader, callback) pair tried first: a ``walker_ros.cdr`` layout's ``unpack`` and what to
        call with its values; bytes it does not recognise take the general path.

        A control or event topic (``ownership.OWNERS``, or ``owner``: the node that publishes
        it in the run) takes messages only from its owner's publishers, the rest are rejected and
        counted - when the executor hands over each message's publisher (``checks_owners()``)."""

        def on_bytes(data: bytes) -> None:
            try:
                if follow_clock:  # the sim time of what the node is answering
                    stamp = cdr.leading_stamp_ns(data)
                    if stamp is not None and stamp > self._sim_ns:
                        self.set_sim_time_ns(stamp)
                if fast is not None:
                    values = fast[0](data)
                    if values is not None:
                        fast[1](values)
                        return
                try:
                    msg = deserialize_message(data, msg_type)
                except Exception as exc:  # any decoding failure is the sender's fault
                    self.reject(topic, f"{len(data)} bytes that do not deserialize: {exc}")
                    return
                callback(msg)
            except Exception as exc:  # #17: no field value of any message may end a node
                self.handler_failed(topic, exc)

        if profile is qos.EVENTS:
            profile = qos.EVENTS_READER
        owner = owner or ownership.OWNERS.get(topic)
        follow_clock = owner is not None and self.USE_SIM_TIME is None and self.CLOCK_FROM_MESSAGES
        mode = ownership.owner_check_mode()
        prof = self.profile
        full_topic = self.resolve_topic_name(topic)
        if owner is None or mode == "off" or mode == "message":
            if prof is not None:
                on_bytes = prof.timed("take", full_topic, on_bytes)
        if owner is None or mode == "off":
            self.create_subscription(msg_type, topic, on_bytes, profile, raw=True)
            return
        if mode == "message":
            self._subscribe_checked_per_message(msg_type, topic, on_bytes, profile, owner)
            return
        guard = ownership.MatchGuard(self, topic, owner)
        admit = guard.admit if prof is None else prof.timed("check", full_topic, guard.admit)

        def take(verdict, data: bytes) -> None:
            if verdict is True:
                if guard.refusing:
                    guard.refusing = False
                    self._owner_back(guard)
                on_bytes(data)
            else:
                self.reject(topic, str(verdict))
                self._stranger_seen(guard)

        def release() -> bool:
            for verdict, data in guard.release():
                take(verdict, data)
            return bool(guard.held)

        def on_guarded(data: bytes) -> None:
            if guard.held:  # keep the order: behind the held ones
                guard.hold(data)
                release()
                return
            verdict = admit()
            if verdict is None:
                guard.hold(data)
                self._look_again()
                return
            take(verdict, data)

        if prof is not None:
            on_guarded = prof.timed("take", full_topic, on_guarded)

        def on_matched(_info) -> None:
            guard.on_graph_change()
            if guard.strangers:
                self._stranger_seen(guard)
            if guard.held:
                release()

        self._held.append(release)
        guard.sub = self.create_subscription(
            msg_type,
            topic,
            on_guarded,
            profile,
            raw=True,
            event_callbacks=SubscriptionEventCallbacks(matched=on_matched),
        )
        self.match_guards.append(guard)

    def _owner_back(self, guard: ownership.MatchGuard) -> None:
        """Only the owner publishes on ``guard``'s topic again, after messages on it were
        refused: the node's step windows forget their current step (``StepWindow.reset``), so the
        run's steps - which went on meanwhile - are plausible again from the next one."""
        for value in vars(self).values():
            window = value.window if isinstance(value, StepJoin) else value
            if isinstance(window, StepWindow):
                window.reset()
        self.counters["owner back after refusals"] += 1
        self.get_logger().info(
            f"only {guard.owner} publishes on {guard.topic} again: taking its messages"
        )
        self.set_status(DiagnosticStatus.OK, "ok")

    def _stranger_seen(self, guard: ownership.MatchGuard) -> None:
        """A stranger publishes on a topic this node takes from its owner: say so once per
        stranger and topic (an ERROR line and diagnostics), and count it."""
        for who in sorted(guard.strangers):
            key = (guard.topic, who)
            if key in self._strangers_reported:
                continue
            self._strangers_reported.add(key)
            self.counters["strangers seen"] += 1
            self.get_logger().error(
                f"{who} publishes on {guard.topic}, which only {guard.owner} may: messages on it "
                "are refused while it is there (the run walks its fallbacks); find and stop that "
                "node, or run in a ROS domain of your own"
            )
            self.set_status(DiagnosticStatus.ERROR, f"stranger {who} on {guard.topic}")

    def _subscribe_checked_per_message(self, msg_type, topic, on_bytes, profile, owner) -> None:
        """``WALKER_ROS_OWNER_CHECKS=message``: each message's publisher GID against the
        owner's (``ownership.TopicOwner``; needs the SingleThreadedExecutor's message info)."""
        check = ownership.TopicOwner(self, topic, owner)

        def take(verdict, data: bytes) -> None:
            if verdict is True:
                on_bytes(data)
            else:
                self.reject(topic, str(verdict))

        def release() -> bool:
            for verdict, data in check.release():
                take(verdict, data)
            return bool(check.held)

        def on_bytes_from(data: bytes, info) -> None:
            gid = bytes(info["publisher_gid"]["data"])
            if check.held:  # keep the order: behind the held ones
                check.hold(gid, data)
                release()
                return
            verdict = check.admit(gid)
            if verdict is None:
                check.hold(gid, data)
                self._look_again()
                return
            take(verdict, data)

        self._held.append(release)
        self.create_subscription(msg_type, topic, on_bytes_from, profile, raw=True)

    def _look_again(self) -> None:
        """Held messages (from a publisher not known yet) are looked at again every 20 ms, by a
        timer that exists only while some are held."""
        if self._held_timer is not None:
            return

        def tick() -> None:
            still = [release() for release in self._held]
            if not any(still) and self._held_timer is not None:
                self.destroy_timer(self._held_timer)
                self._held_timer = None

        self._held_timer = self.wall_timer(0.02, tick)

    def handler_failed(self, topic: str, exc: Exception) -> None:
        """A message its handler could not take (a value no check foresaw): rejected and counted
        like any bad message, with the first traceback logged, and the node carries on."""
        self.counters["messages a handler failed on"] += 1
        if self.counters["messages a handler failed on"] == 1:
            import traceback

            self.get_logger().error(
                f"a message on {topic} made its handler fail (a check is missing here): "
                + "".join(traceback.format_exception(exc)).rstrip()
            )
        self.reject(topic, f"its handler failed: {type(exc).__name__}: {exc}")

    def put_step(self, join: StepJoin, name: str, step: int, msg: Any, topic: str) -> list:
        """``join.put``, with a step outside the plausible window rejected and counted."""
        try:
            return join.put(name, step, msg)
        except OutOfWindow as exc:
            self.reject(topic, str(exc))
            return []

    def put_steps(self, joins: list[StepJoin], name: str, step: int, msg: Any, topic: str) -> list:
        """One message into several joins (e.g. a slope estimate that serves the mid-stance and
        the contact joins): each join that can place it takes it; the message is rejected, and
        counted once, only when none can. The steps each join completes, in the joins' order."""
        why = [join.problem(name, step) for join in joins]
        if all(w is not None for w in why):
            self.reject(topic, str(why[0]))
            return [[] for _ in joins]
        return [
            join.put(name, step, msg) if w is None else []
            for join, w in zip(joins, why, strict=True)
        ]

    def reject(self, topic: str, why: str) -> None:
        """Count and log (throttled) a message that cannot be used; the node carries on."""
        self.rejected[topic] += 1
        self.get_logger().warning(
            f"rejected a message on {topic}: {why} ({self.rejected[topic]} rejected so far)",
            throttle_duration_sec=2.0,
        )

    # -- the graph ----------------------------------------------------------------------------
    def graph_ready(
        self, nodes: list[str], publishers: list, needed_topics: list[str], recorder: str
    ) -> bool:
        """Whether the graph is up: every node in ``nodes`` exists, every known subscriber of
        ``publishers``' topics is matched, each of ``needed_topics`` has a publisher, and the
        ``recorder`` node (if named) subscribes to every topic the waited-for nodes publish."""
        present = set(self.get_node_names())
        if not all(n in present for n in nodes):
            return False
        for pub in publishers:
            if pub.get_subscription_count() < self.count_subscribers(pub.topic_name):
                return False
        for topic in needed_topics:
            if self.count_publishers(self.resolve_topic_name(topic)) < 1:
                return False
        if recorder:
            waited = set(nodes) | {self.get_name()}
            for topic, _types in self.get_topic_names_and_types():
                if topic == "/rosout":  # not recorded by default (wall-time stamps)
                    continue
                pubs = {i.node_name for i in self.get_publishers_info_by_topic(topic)}
                if (pubs - {recorder}) & waited:
                    subs = {i.node_name for i in self.get_subscriptions_info_by_topic(topic)}
                    if recorder not in subs:
                        return False
        return True

    # -- diagnostics --------------------------------------------------------------------------
    def set_status(self, level: int, message: str) -> None:
        changed = (level, message) != (self.diag_level, self.diag_message)
        self.diag_level, self.diag_message = level, message
        if changed:
            self.publish_diagnostics()

    def diagnostic_values(self) -> dict[str, str]:
        return {}

    def ready_details(self) -> str:
        """What the node's one 'ready' line says (the values it took from its scenario)."""
        if self.scenario is None:
            given = ", ".join(
                f"{s.name} = {self.p[s.name]!r}" for s in self.PARAMS if s.from_scenario
            )
            return f"scenario values given ({given})" if given else ""
        taken = ", ".join(f"{n} = {self.p[n]!r}" for n in self.from_scenario)
        return f"scenario {self.scenario.name!r}" + (f" ({taken})" if taken else "")

    #: wall seconds between diagnostics that say nothing new (below diagnostic_aggregator's
    #: default 5 s before a status counts as stale)
    DIAGNOSTICS_HEARTBEAT_S = 4.0

    def _diagnostic_content(self) -> tuple[int, str, dict[str, str]]:
        values = {f"rejected {k}": str(v) for k, v in sorted(self.rejected.items())}
        values.update({k: str(v) for k, v in sorted(self.counters.items())})
        values.update(self.diagnostic_values())
        return self.diag_level, self.diag_message, values

    def _diagnostics_due(self) -> None:
        """Every ``DIAGNOSTICS_PERIOD_S``: diagnostics when something changed, else only every
        ``DIAGNOSTICS_HEARTBEAT_S`` - an idle node costs almost nothing, and a status is stamped
        at the sim time of the input it reports on."""
        content = self._diagnostic_content()
        key = (content[0], content[1], tuple(content[2].items()))
        if key == self._diag_sent and (
            time.monotonic() - self._diag_sent_at < self.DIAGNOSTICS_HEARTBEAT_S
        ):
            return
        self.publish_diagnostics(content)

    def publish_diagnostics(self, content: tuple | None = None) -> None:
        level, message, values = content if content is not None else self._diagnostic_content()
        self._diag_sent = (level, message, tuple(values.items()))
        self._diag_sent_at = time.monotonic()
        status = DiagnosticStatus(
            level=level,
            name=f"{self.get_namespace().rstrip('/')}/{self.get_name()}",
            message=message,
            hardware_id="walker_ros",
            values=[KeyValue(key=k, value=v) for k, v in values.items()],
        )
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = self.get_clock().now().to_msg()
        self._diag_pub.publish(arr)

    def on_shutdown(self) -> None:
        """Called once after spinning ends (SIGINT, SIGTERM, or exit_code set)."""


def run_node(factory: Callable[[], WalkerNode], prog: str, argv: list[str] | None = None) -> int:
    """Start ROS, build the node, spin until it sets ``exit_code`` or a signal arrives: one node
    in its process, as ``ros2 run walker_ros <exe>`` starts it (``run_nodes`` with one)."""
    return run_nodes([(factory, prog)], prog, argv)


def run_nodes(
    components: list[tuple[Callable[..., WalkerNode], str]],
    prog: str,
    argv: list[str] | None = None,
    cli_args: list[str] | None = None,
) -> int:
    """Start ROS, build every component (``(node class, its program name)``), add them all to one
    executor and spin until every node has set ``exit_code`` or a signal arrives.

    ``cli_args``: the ``--ros-args`` each component is built with (None: the process's command
    line, as for one node). SIGINT and SIGTERM stop the loop within 0.25 s; a node class with
    ``DRAIN_S > 0`` (the recorder) first keeps taking queued messages for ``DRAIN_S`` seconds, so
    nothing already sent is lost. Then each node's ``on_shutdown`` runs, those that drain last.
    The status: the first node's (the simulator's, in a container that holds it) unless another
    node failed (not 0 and not DATA_LOST), whose status it then is.
    """
    args = sys.argv if argv is None else argv
    if "-h" in args[1:] or "--help" in args[1:]:
        return _help(components[0][0], prog)
    factories = [f for f, _ in components]
    drain_s = max(float(getattr(f, "DRAIN_S", 0.0)) for f in factories)
    set_command_line(args)
    grace_s = max(float(getattr(f, "STOP_GRACE_S", STOP_GRACE_S)) for f in factories)
    stop = _StopSignals(prog, grace_s=drain_s + grace_s)
    try:
        ownership.owner_check_mode()  # a bad WALKER_ROS_OWNER_CHECKS: refused at once
        # Our own SIGINT/SIGTERM handling: it only asks the loop below to stop, so the context is
        # never shut down under a spinning executor (seen to hang the EventsExecutor).
        stop.install()
        watch_launcher(prog)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        executor = make_executor()
    except Exception as exc:  # e.g. a --params-file that is missing or not YAML
        print(
            f"{prog}: cannot start: {exc}\n{prog}: check the --ros-args (and that every "
            "--params-file exists and is valid YAML)",
            file=sys.stderr,
        )
        return EXIT_CONFIG
    nodes: list[tuple[WalkerNode, str]] = []
    code = EXIT_OK
    for factory, name in components:
        try:
            node = factory() if cli_args is None else factory(cli_args=cli_args)
        except ConfigError as exc:
            print(f"{name}: {exc}", file=sys.stderr)
            code = EXIT_CONFIG
            break
        nodes.append((node, name))
    if code == EXIT_CONFIG:
        for node, _ in nodes:
            node.destroy_node()
        nodes = []
    for node, _ in nodes:
        details = node.ready_details()
        node.get_logger().info("ready" + (f": {details}" if details else ""))
        executor.add_node(node)
    if nodes:
        wait = 0.25  # how soon a signal is noticed
        crashed = False
        try:
            while rclpy.ok() and stop.signum is None and any(n.exit_code is None for n, _ in nodes):
                executor.spin_once(timeout_sec=wait)
            if stop.signum is not None:
                end = time.monotonic() + drain_s
                while time.monotonic() < end:
                    executor.spin_once(timeout_sec=0.02)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        except Exception as exc:  # a bug in a callback: say so in one line, keep the traceback
            import traceback

            print(f"{prog}: crashed: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
            traceback.print_exc()
            crashed = True
        finally:
            codes = _shut_down(nodes)
            code = exit_codes.CRASH if crashed else _combined(codes, nodes)
            stop.work_done(code)
            executor.shutdown()
            for node, _ in nodes:
                node.destroy_node()
    if rclpy.ok():
        rclpy.shutdown()
    stop.ended()
    return code


def _shut_down(nodes: list[tuple[WalkerNode, str]]) -> list[int]:
    """Each node's ``on_shutdown`` (those that drain - the recorder - last), its 'published' line
    and its status."""
    order = sorted(nodes, key=lambda item: float(getattr(item[0], "DRAIN_S", 0.0)) > 0)
    for node, _ in order:
        node.on_shutdown()
    codes = []
    for node, name in nodes:
        sent = {
            k[len("published ") :]: v
            for k, v in node.counters.items()
            if k.startswith("published ")
        }
        if sent:  # what this node says it sent, for checking recordings against
            print(
                f"{name}: published " + ", ".join(f"{t} {n}" for t, n in sorted(sent.items())),
                flush=True,
            )
        if node.profile is not None:
            print("\n".join(node.profile.lines(node.get_fully_qualified_name())), flush=True)
        codes.append(node.exit_code if node.exit_code is not None else EXIT_OK)
    return codes


def _combined(codes: list[int], nodes: list[tuple[WalkerNode, str]]) -> int:
    """One status for a process of several nodes (see ``run_nodes``)."""
    failed = [
        (c, name)
        for c, (_, name) in zip(codes[1:], nodes[1:], strict=True)
        if c not in (EXIT_OK, exit_codes.DATA_LOST)
    ]
    if len(nodes) > 1:
        for c, name in failed:
            print(f"{name}: ended with status {c}", file=sys.stderr, flush=True)
    if failed and codes[0] in (EXIT_OK, exit_codes.FELL):
        return failed[0][0]
    if codes[0] == EXIT_OK and exit_codes.DATA_LOST in codes:
        return exit_codes.DATA_LOST
    return codes[0]


#: seconds a node may take to end after SIGINT/SIGTERM (beyond its DRAIN_S) before it is ended
#: by force (a node class may set its own); below the launcher's 10 s before SIGKILL, so that what
#: hung is printed first
STOP_GRACE_S = 5.0
#: seconds the process may take to end once its work is done (on_shutdown ran)
TEARDOWN_GRACE_S = 2.0


class _StopSignals:
    """SIGINT and SIGTERM for ``run_node``: a handler that only asks the spin loop to stop, and a
    thread that makes sure the process ends.

    A Python signal handler runs only when the main thread is executing Python; a node whose main
    thread is stuck in the middleware would never see the signal (measured: a node that had not
    stopped 10 s after SIGTERM was killed by the launcher, which failed the run). So the signal
    also wakes a thread of its own (``signal.set_wakeup_fd``: the interpreter's C-level handler
    writes the signal number to a socket, whichever thread took the signal). If the node's work is
    not done ``grace_s`` after the signal, or the process has not ended ``TEARDOWN_GRACE_S``
    after its work was done (``on_shutdown`` ran: the bag is closed, everything sent; only the
    middleware's teardown or the interpreter's exit hangs), the thread prints every thread's stack
    and ends the process with ``os._exit``: with ``exit_codes.STOP_HUNG`` in the first case, the
    node's own status in the second. A second signal ends the process at once the same way."""

    def __init__(self, prog: str, grace_s: float) -> None:
        self.prog = prog
        self.grace_s = grace_s
        self.signum: int | None = None
        self.code: int | None = None  # set once the node's work is done
        self._ended = threading.Event()
        self._done_at: float | None = None

    def install(self) -> None:
        import socket

        def on_signal(signum, _frame) -> None:
            self.signum = signum

        signal.signal(signal.SIGINT, on_signal)  # raises ValueError off the main thread
        signal.signal(signal.SIGTERM, on_signal)
        rfd, wfd = socket.socketpair()
        wfd.setblocking(False)
        signal.set_wakeup_fd(wfd.fileno(), warn_on_full_buffer=False)
        self._sockets = (rfd, wfd)  # kept open for the life of the process
        threading.Thread(target=self._watch, args=(rfd,), daemon=True, name="stop").start()

    def work_done(self, code: int) -> None:
        """The node's work is done (bag closed, everything sent): from now on SIGINT/SIGTERM are
        ignored - a launcher stopping what is left may signal a node that ends by itself, and
        the interpreter's finalisation puts back the default action (which ended such a node
        with status 143); the watch thread still ends a teardown that hangs."""
        self.code = code
        self._done_at = time.monotonic()
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)

    def ended(self) -> None:
        self._ended.set()

    def _watch(self, rfd) -> None:
        first = rfd.recv(1)  # blocks until a signal arrives
        if self.signum is None and first:
            self.signum = first[0]
        deadline = time.monotonic() + self.grace_s
        rfd.settimeout(0.05)
        while True:
            try:
                if rfd.recv(1):
                    break  # a second signal
            except TimeoutError:
                pass
            now = time.monotonic()
            done_at = self._done_at
            if done_at is None and now > deadline:
                break
            if done_at is not None and now > done_at + TEARDOWN_GRACE_S:
                break
        self._force()  # unless the process ended first (this thread is a daemon)

    def _force(self) -> None:
        import faulthandler
        import os

        work = "its work was done" if self.code is not None else "its work was not done"
        if self._ended.is_set():
            work += ", run_node had returned"
        print(
            f"{self.prog}: did not end after signal {self.signum} ({work}); ending it now. "
            "Where each thread was:",
            file=sys.stderr,
            flush=True,
        )
        faulthandler.dump_traceback(file=sys.stderr, all_threads=True)
        sys.stdout.flush()
        os._exit(self.code if self.code is not None else exit_codes.STOP_HUNG)


#: environment variable naming the launcher's pid (scripts/walker_stack.sh sets it): a node ends
#: itself (as on SIGTERM: the recorder drains and closes its bag) when that process is gone
LAUNCHER_PID_ENV = "WALKER_LAUNCHER_PID"


def watch_launcher(prog: str) -> int | None:
    """If ``WALKER_LAUNCHER_PID`` names a process, end this node with SIGTERM once it has gone.

    A parent-death signal (``PR_SET_PDEATHSIG``) would only see the node's direct parent, which
    need not be the launcher (``ros2 run`` of a full install keeps its own process between
    them), so the launcher names itself. Linux ``pidfd_open`` is woken the moment it exits
    (zombie or not, and immune to its pid being reused); elsewhere the pid is polled every
    0.5 s. Returns the pid watched, or None."""
    import os

    text = os.environ.get(LAUNCHER_PID_ENV, "").strip()
    if not text:
        return None
    try:
        pid = int(text)
    except ValueError:
        print(f"{prog}: ignoring {LAUNCHER_PID_ENV}={text!r} (not a pid)", file=sys.stderr)
        return None
    if pid <= 1:
        return None

    def gone() -> None:
        print(f"{prog}: the launcher (pid {pid}) is gone; stopping", file=sys.stderr, flush=True)
        os.kill(os.getpid(), signal.SIGTERM)

    def watch() -> None:
        try:
            fd = os.pidfd_open(pid)
        except ProcessLookupError:
            gone()
            return
        except (AttributeError, OSError):
            fd = None
        if fd is not None:
            import select

            poller = select.poll()
            poller.register(fd, select.POLLIN)
            while not poller.poll(None):
                pass
            gone()
            return
        while _alive(pid):
            time.sleep(0.5)
        gone()

    threading.Thread(target=watch, daemon=True, name="launcher-watch").start()
    return pid


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists and has not exited (a zombie has)."""
    import os

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return True


def make_executor():
    """rclpy's EventsExecutor (the default: the owner checks are graph-based and need no message
    info), or the SingleThreadedExecutor with ``WALKER_ROS_EXECUTOR=single`` and always with
    ``WALKER_ROS_OWNER_CHECKS=message`` (per-message publisher checks need its message info)."""
    import os

    chosen = os.environ.get("WALKER_ROS_EXECUTOR", "events")
    if chosen not in ("events", "single"):
        raise ValueError(f"WALKER_ROS_EXECUTOR={chosen!r} is not one of events, single")
    if chosen == "single" or ownership.owner_check_mode() == "message":
        return SingleThreadedExecutor()
    from rclpy.experimental import EventsExecutor

    return EventsExecutor()


def _help(factory, prog: str) -> int:
    cls = factory if isinstance(factory, type) else None
    doc = (cls.__doc__ or "").strip() if cls else ""
    print(f"usage: {prog} [--ros-args --params-file FILE -p NAME:=VALUE ...]\n")
    if doc:
        print(doc + "\n")
    if cls is not None:
        print("parameters:")
        for s in cls.PARAMS:
            unit = f"; unit {s.unit}" if s.unit else ""
            print(
                f"  {s.name} (default {s.default_text()}; allowed {s.allowed()}{unit}): "
                f"{s.description}"
            )
    return EXIT_OK
