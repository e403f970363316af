"""What every walker node shares: checked parameters, safe (owner-checked, counted) subscriptions
and counting publishers, the step joins' validate-reject-join, diagnostics and the end of the run.

Running a node (its process: start, signals, the launcher watch, the executor) is
``walker_ros.ros.process``; the private rclpy internals the base relies on are
``walker_ros.ros.rclpy_compat``."""

from __future__ import annotations

import importlib
import inspect
import time
from collections import Counter
from collections.abc import Callable
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rclpy.time import Time as RclTime

from walker_ros import cdr, exit_codes
from walker_ros.core.control.step_join import OutOfWindow, StepJoin, StepWindow
from walker_ros.ros import ownership, profile, qos, rclpy_compat
from walker_ros.ros.params import (
    EXIT_ON_RUN_END,
    SHARED,
    ParamSpec,
    command_line,
    declare_all,
    given_parameters,
    given_value,
)
from walker_ros.ros.rclpy_compat import SimTimeNode

EXIT_OK = exit_codes.OK
EXIT_CONFIG = exit_codes.BAD_INPUT


#: A publish call longer than this is counted and logged as blocked (``CountingPublisher``).
PUBLISH_BLOCKED_S = 0.5
BLOCKED_KEY = "publish calls blocked"
LONGEST_BLOCKED_KEY = "longest blocked publish (ms)"
BLOCKED_TOTAL_KEY = "time in blocked publish calls (ms)"


class CountingPublisher:
    """A publisher and the number of messages it sent, so a recording can be checked against it.

    It also times each write: a write can block inside the middleware for as long as a reader's
    process is stopped (SIGSTOP, a debugger) while it holds the lock of its Fast DDS
    shared-memory port, which every writer to that reader takes to push a sample. Measured with
    a bare rclpy writer and reader (no walker code): 2 of 392 stops of the reader of 300 ms held
    a publish for 300 and 301 ms. Nothing in the node runs meanwhile (no timer, no timeout), so
    a write longer than ``PUBLISH_BLOCKED_S`` is counted (``BLOCKED_KEY``; the time in such
    writes in ``BLOCKED_TOTAL_KEY``, the longest in ``LONGEST_BLOCKED_KEY``) and passed to
    ``on_blocked`` (the node logs it): a hold that no timeout of the node's could end is then
    visible on /diagnostics (docs/reliability.md). In the stack a held write returns after whole
    seconds (1, 2, 3 s were seen) and the next one is held again, so a node creeps on while the
    reader is stopped. The two clock reads cost about 0.1 us a write."""

    def __init__(
        self,
        pub,
        counters: Counter,
        prof: profile.Profile | None = None,
        on_blocked: Callable[[str, float], None] | None = None,
    ) -> None:
        self.pub = pub
        self.counters = counters
        self.key = f"published {pub.topic_name}"
        self.sent = 0
        self.on_blocked = on_blocked
        if prof is not None:  # WALKER_ROS_PROFILE=1: the middleware's write, timed
            self._write = prof.timed("publish", pub.topic_name, pub.publish)
        else:
            self._write = pub.publish

    def publish(self, msg) -> None:
        t0 = time.monotonic()
        self._write(msg)
        took_s = time.monotonic() - t0
        self.sent += 1
        self.counters[self.key] = self.sent
        if took_s > PUBLISH_BLOCKED_S:
            took_ms = round(took_s * 1000.0)
            self.counters[BLOCKED_KEY] += 1
            self.counters[BLOCKED_TOTAL_KEY] += took_ms
            self.counters[LONGEST_BLOCKED_KEY] = max(self.counters[LONGEST_BLOCKED_KEY], took_ms)
            if self.on_blocked is not None:
                self.on_blocked(self.pub.topic_name, took_s)

    def __getattr__(self, name: str):
        return getattr(self.pub, name)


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
    #: Core modules with compiled code, data computed once, or a slow import (scipy.optimize) this
    #: node runs: each one's ``prepare()`` loads it at start (imported only then: the recorder and
    #: the estimator need neither numba nor scipy.optimize).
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
        self._clock_ns = -1  # the sim time the clock's override was last set to
        if self.USE_SIM_TIME is None:  # a clock on sim time that the node sets itself
            rclpy_compat.activate_ros_time(self._clock)
            self.set_sim_time_ns(0)
            self._sync_clock()
            self.add_on_set_parameters_callback(self._fixed_use_sim_time)
            # rclpy stamps a parameter event with its clock as it publishes it: bring the clock
            # to the sim time first
            self.add_pre_set_parameters_callback(self._sync_before_parameters)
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

    def get_logger(self):
        """This node's logger: rclpy's, at a few microseconds a line (``rclpy_compat.FastLogger``;
        rclpy's own costs ~0.45 ms a line, which is a late tick at 1 kHz)."""
        fast = self.__dict__.get("_fast_logger")
        if fast is None:
            fast = self.__dict__["_fast_logger"] = rclpy_compat.FastLogger(super().get_logger())
        return fast

    def _on_run_end(self, msg) -> None:
        if self.run_end is not None:
            return
        self.run_end = (int(msg.status), str(msg.reason)[:200])
        self.run_end_ticks = int(msg.ticks)
        # the node's last counters now, while the recorder still takes them: the 1 s diagnostics
        # timer missed what came in a run's last second (a fast 12-step run ended 0.5 s after
        # the bad messages of test_bad_messages_..., and their rejections were never reported)
        self.publish_diagnostics()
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
        sub = rclpy_compat.clock_subscription(self)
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
        parameter events, the run's end) reads this sim time until the next call.

        Lazily: a node sets it for every message it takes (thousands a second), and reads its
        clock a few times a second; the override (an rclpy ``Time`` and a call into rcl, about
        a fifth of a tick's handler in the profile) is made when the clock is read -
        ``get_clock()`` and the pre-set-parameters callback bring it up to date first."""
        self._sim_ns = ns

    def _sync_clock(self) -> None:
        ns = self._sim_ns
        if ns != self._clock_ns and self.USE_SIM_TIME is None:
            self._clock.set_ros_time_override(RclTime(nanoseconds=ns))
            self._clock_ns = ns

    def get_clock(self):
        """The node's clock, at the latest sim time (``set_sim_time_ns``)."""
        self._sync_clock()
        return self._clock

    def _sync_before_parameters(self, params):
        self._sync_clock()
        return params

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
        return self.create_timer(period_s, _without_timer_info(callback), clock=self._steady)

    # -- output -------------------------------------------------------------------------------
    def publisher(self, msg_type, topic: str, profile) -> CountingPublisher:
        """A publisher that counts what it sent (reported on /diagnostics as 'published ...')."""
        pub = self.create_publisher(msg_type, topic, profile)
        return CountingPublisher(pub, self.counters, self.profile, self._publish_blocked)

    def _publish_blocked(self, topic: str, took_s: float) -> None:
        self.get_logger().warning(
            f"publishing on {topic} blocked for {took_s:.1f} s inside the middleware: is a "
            "reader's process stopped (SIGSTOP, a debugger)? A stopped reader can hold the lock "
            "of its shared-memory port; nothing in this node ran meanwhile (docs/reliability.md)"
        )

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

    def take_step(
        self,
        joins: StepJoin | list[StepJoin],
        name: str,
        msg: Any,
        topic: str,
        problem: Callable[[Any], str | None] | None = None,
    ) -> list:
        """The validate-reject-join of an event callback: ``msg`` is rejected and counted when
        ``problem(msg)`` says what is wrong with it (``walker_ros.ros.event_checks``), else put
        at its ``step`` into ``joins`` - one join (``put_step``) or each of a list that can place
        it (``put_steps``). Returns the steps that completes: a list, or one list a join."""
        why = problem(msg) if problem is not None else None
        if why is not None:
            self.reject(topic, why)
            return [[] for _ in joins] if isinstance(joins, list) else []
        if isinstance(joins, list):
            return self.put_steps(joins, name, msg.step, msg, topic)
        return self.put_step(joins, name, msg.step, msg, topic)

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
        self,
        nodes: list[str],
        publishers: list,
        needed_topics: list[str],
        recorder: str,
        recorder_matched: dict[str, int] | None = None,
    ) -> bool:
        """Whether the graph is up: every node in ``nodes`` exists, every known subscriber of
        ``publishers``' topics is matched, each of ``needed_topics`` has a publisher, and the
        ``recorder`` node (if named) subscribes to every topic the waited-for nodes publish -
        and, given ``recorder_matched`` (topic -> the writers the recorder's reader has
        matched, as it reports them), has matched at least as many writers on it as this
        graph shows the waited-for nodes having (strangers' writers are not waited for)."""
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
                infos = self.get_publishers_info_by_topic(topic)
                writers = sum(1 for i in infos if i.node_name in waited and i.node_name != recorder)
                if writers:
                    subs = {i.node_name for i in self.get_subscriptions_info_by_topic(topic)}
                    if recorder not in subs:
                        return False
                    if recorder_matched is not None and recorder_matched.get(topic, 0) < writers:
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
        key = self._diagnostics_key(content)
        if key == self._diag_sent and (
            time.monotonic() - self._diag_sent_at < self.DIAGNOSTICS_HEARTBEAT_S
        ):
            return
        self.publish_diagnostics(content)

    #: values whose change alone waits for the heartbeat: counts that move because the node
    #: records its own diagnostics (the recorder: each report it records is one more message and,
    #: flushed, one more flush - published at once, that was a report, a record and an fsync every
    #: second of an idle run, for ever)
    DIAGNOSTICS_QUIET: tuple[str, ...] = ()

    def _diagnostics_key(self, content: tuple) -> tuple:
        level, message, values = content
        quiet = self.DIAGNOSTICS_QUIET
        return (level, message, tuple((k, v) for k, v in values.items() if k not in quiet))

    def publish_diagnostics(self, content: tuple | None = None) -> None:
        content = content if content is not None else self._diagnostic_content()
        level, message, values = content
        self._diag_sent = self._diagnostics_key(content)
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


def _without_timer_info(callback: Callable[[], None]) -> Callable[[], None]:
    """``callback`` as a function that carries its (empty) signature. On every call of a timer
    rclpy looks with ``inspect.signature`` for a ``TimerInfo`` parameter to fill in; for a bound
    method that takes 14 us, for a function with ``__signature__`` 2.5 us (measured here) - at
    1 kHz the sim's realtime timer paid it on every control tick, and it was the largest part of
    an idle node's Python time (py-spy)."""

    def call() -> None:
        callback()

    call.__signature__ = inspect.Signature()  # type: ignore[attr-defined]
    call.__name__ = getattr(callback, "__name__", "timer")
    return call
