"""recorder_node: every topic of the run into a rosbag2 bag (MCAP storage), exactly as received.

Subscribes from its start to every topic of the stack with its known type and QoS
(``qos.WALKER_TOPICS``: a short-lived publisher such as walker_push is recorded even if it comes
and goes between two discovery passes), and to each other topic as it appears in the graph (raw:
the serialized bytes are written untouched), with the QoS its publishers offer (reliable and
transient-local when all of them are),
records the offered QoS in the bag, the parameters of every node it sees (MCAP metadata records
``parameters:<node>``) and the scenario file (attachment ``scenario.yaml``). The open chunk is
flushed to disk every ``flush_period_s`` of wall time and every ``flush_sim_period_s`` of sim time
(from /clock), so a kill -9 loses at most that; ``walker_bag repair`` then recovers the rest. While
it writes it holds the bag's lock (``walker_ros.bag.lock``), so repair refuses a bag being recorded.
On SIGINT/SIGTERM it first takes what is still queued, then writes the summary and metadata.yaml.
If a write fails (a full disk, a file-size limit) it stops recording at once, says so in one line,
leaves the file as it is on disk (readable up to its last whole record; ``walker_bag repair``
recovers it) and exits with status 7 (``exit_codes.DISK_FULL``; 1 for another write error).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from rcl_interfaces.srv import GetParameters, ListParameters
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.parameter import parameter_value_to_python
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from walker_ros import cdr, exit_codes
from walker_ros.bag import gaps
from walker_ros.bag.metadata import qos_dict
from walker_ros.bag.writer import BagWriteError, BagWriter
from walker_ros.core.sim.scenario import ScenarioError, parse_scenario_bytes, read_scenario_bytes
from walker_ros.ros import node_params, ownership, qos, transport
from walker_ros.ros.node_base import WalkerNode
from walker_ros.ros.params import ConfigError
from walker_ros.ros.paths import scenario_path
from walker_ros.ros.process import run_node

_REL = {ReliabilityPolicy.RELIABLE: "reliable", ReliabilityPolicy.BEST_EFFORT: "best_effort"}
_DUR = {
    DurabilityPolicy.TRANSIENT_LOCAL: "transient_local",
    DurabilityPolicy.VOLATILE: "volatile",
}
_HIST = {HistoryPolicy.KEEP_LAST: "keep_last", HistoryPolicy.KEEP_ALL: "keep_all"}


class RecorderNode(WalkerNode):
    """Recorder node (see the module docstring)."""

    DRAIN_S = 0.5
    RUN_END_DRAIN_S = 1.0  # what is still queued, and the other nodes' last words, go in first
    #: closing a long bag (summary, index, metadata.yaml, fsync) on a loaded machine may take a
    #: while; the launchers wait longer for the recorder than for the other nodes
    STOP_GRACE_S = 25.0
    PROGRESS_EVERY = 50  # /clock messages between recorded_clock reports
    # sim time from the /clock it records (a time-source reader of /clock would cost a second
    # Python callback per tick, and the sim paces itself on how fast the recorder is)
    USE_SIM_TIME = None
    CLOCK_FROM_MESSAGES = False
    #: the recorder's own process reads the shipped profile with a 30 s health check of its
    #: shared-memory port (``walker_ros.ros.transport``: a reader stopped for seconds was
    #: sometimes cut off from the simulator)
    OWN_DDS_PROFILE = True
    PARAMS = node_params.RECORDER

    def __init__(self, cli_args: list[str] | None = None) -> None:
        super().__init__("recorder", cli_args=cli_args)
        p = self.p
        if not p["bag_path"]:
            raise ConfigError("parameter 'bag_path' is empty; allowed: a directory path to create")
        scenario: tuple[Path, bytes] | None = None
        if p["scenario"]:  # checked as the sim checks it (size, UTF-8, no aliases, the keys)
            path = scenario_path(p["scenario"])
            try:
                data = read_scenario_bytes(path)
                parse_scenario_bytes(data, f"scenario file {path}")
            except ScenarioError as exc:
                raise ConfigError(f"parameter 'scenario' = {p['scenario']!r}: {exc}") from None
            scenario = (path, data)
        try:
            self.bag = BagWriter(Path(p["bag_path"]))
        except (FileExistsError, OSError) as exc:
            raise ConfigError(f"parameter 'bag_path' = {p['bag_path']!r}: {exc}") from None
        self.wanted = {t for t in p["topics"] if t}
        self.excluded = {t for t in p["exclude_topics"] if t}
        self.keep_all = {t for t in p["keep_all_topics"] if t}
        self.subs: dict[str, object] = {}
        self.unusable: set[str] = set()
        self.params_done: set[str] = set()
        self.params_pending: dict[str, tuple] = {}
        self.params_tries: dict[str, int] = {}
        self.last_flush_sim_ns: int | None = None
        self.last_flush_wall = time.monotonic()
        self.flushed_count = 0
        self.write_error: BagWriteError | None = None
        self.scenario_attached = False
        # ticks that never arrived (stamps of /clock and the joint states more than a tick apart)
        self.gaps = gaps.GapTracker(p["control_rate_hz"])
        self.tick_ns = 1e9 / p["control_rate_hz"]
        if scenario is not None:
            self.attach_scenario_bytes(*scenario)
        # What has been written, for sim_node to pace itself on in lockstep: the sim time of the
        # last /clock written, every PROGRESS_EVERY clocks, and twice a second if it changed (a
        # timer any faster costs idle CPU; a pausing sim resumes on the per-50 reports). The
        # first report (transient-local, so a sim that starts later gets it) means "ready".
        self.pub_progress = self.create_publisher(Clock, f"~/{qos.RECORDED_CLOCK}", qos.PROGRESS)
        self.excluded.add(self.pub_progress.topic_name)
        self.recorded_clock_ns = -1
        self.progress_sent_ns = -1
        self.ready_reported = False
        self.clocks_since_progress = 0
        # How many writers the reader of each recorded topic has matched, on every change (looked
        # at twice a second): sim_node walks only once these cover every writer of
        # the nodes it waits for in its own graph. Its graph cannot show whether another node's
        # writer and this node's reader have matched: a short run under load once began before
        # the recorder had matched the DCLF node and the estimator, and lost all they sent.
        self.pub_matched = self.create_publisher(
            DiagnosticStatus, f"~/{qos.MATCHED_WRITERS}", qos.PROGRESS
        )
        self.excluded.add(self.pub_matched.topic_name)
        self.matched_sent: dict[str, int] | None = None
        for topic, (type_name, profile) in qos.WALKER_TOPICS.items():
            if (self.wanted and topic not in self.wanted) or topic in self.excluded:
                continue
            self.start_recording(topic, type_name, [self._offered(profile)], profile)
        self.discover()
        # One housekeeping timer, not one per chore: a timer's wake-up of an idle node costs
        # more than these chores (make bench, idle line). It runs at the shortest period and does
        # each chore when it is due.
        now = time.monotonic()
        self.chores = [
            [self.REPORT_PERIOD_S, self.report, now],
            [p["discovery_period_s"], self.discover, now],
            [p["flush_period_s"], self.flush_if_due, now],
        ]
        self.wall_timer(min(c[0] for c in self.chores), self.housekeeping)
        how = (
            f" (shared-memory health check {transport.RECORDER_SHM_HEALTH_CHECK_MS // 1000} s)"
            if transport.recorder_profile_in_force()
            else ""
        )
        self.get_logger().info(f"recording to {self.bag.dir}{how}")

    def attach_scenario(self, name_or_path: str) -> None:
        """Store a scenario file in the bag, checked as the sim checks it (size, UTF-8, no YAML
        aliases, the keys); ``ScenarioError`` or ``OSError`` if it cannot be used."""
        path = scenario_path(name_or_path)
        data = read_scenario_bytes(path)
        parse_scenario_bytes(data, f"scenario file {path}")
        self.attach_scenario_bytes(path, data)

    def attach_scenario_bytes(self, path: Path, data: bytes) -> None:
        self.bag.custom["scenario_file"] = str(path)
        if self.guarded(
            self.bag.add_attachment, "scenario.yaml", "application/yaml", data, time.time_ns()
        ):
            self.scenario_attached = True

    # -- topics -------------------------------------------------------------------------------
    def discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subs or topic in self.unusable or topic in self.excluded:
                continue
            if self.wanted and topic not in self.wanted:
                continue
            pubs = self.get_publishers_info_by_topic(topic)
            if not pubs:
                continue
            offered = [self._offered(i.qos_profile) for i in pubs]
            self.start_recording(topic, types[0], offered, self._reader_profile(pubs))
        if self.p["record_parameters"]:
            self.fetch_parameters()

    def _reader_profile(self, pubs) -> QoSProfile:
        """Reliable if every publisher is, transient-local if every one is, ``queue_depth``."""
        reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in pubs)
        latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in pubs)
        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=self.p["queue_depth"],
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
        )

    def start_recording(self, topic: str, type_name: str, offered: list[dict], profile) -> None:
        """Record ``topic``: a channel in the bag with the ``offered`` QoS, and a raw subscription
        with ``profile``'s reliability and durability and a queue of ``queue_depth``.

        The sim paces itself on the recorder's progress so its per-tick topics never overflow that
        queue (a KEEP_ALL reader would make the sim's publish fail when the recorder lags). The
        ``keep_all_topics`` (pushes, which anyone may flood) are read with KEEP_ALL when reliable:
        a publisher faster than the recorder is held back by its own history instead of the
        recorder dropping the oldest unseen."""
        if self.write_error is not None:
            return
        try:
            cls = qos.msg_class(type_name)
            self.bag.add_topic(topic, type_name, offered)
        except BagWriteError as exc:
            self.stop_on_write_error(exc)
            return
        except Exception as exc:  # a type this process cannot load or find the .msg of
            self.unusable.add(topic)
            self.get_logger().warning(f"cannot record {topic} ({type_name}): {exc}")
            return
        keep_all = topic in self.keep_all and profile.reliability == ReliabilityPolicy.RELIABLE
        reader = QoSProfile(
            history=HistoryPolicy.KEEP_ALL if keep_all else HistoryPolicy.KEEP_LAST,
            depth=self.p["queue_depth"],
            reliability=profile.reliability,
            durability=profile.durability,
        )
        is_clock = topic == "/clock"
        per_tick = topic in gaps.TICK_TOPICS
        # The per-tick topics are the simulator's: they are recorded as they come (what was on
        # the wire), but a stranger's stamps must not move the recording's sim time or make
        # gaps (#22: a /clock 1000 s ahead from another node was a 199,999-tick gap record).
        guard = ownership.MatchGuard(self, topic, "sim") if per_tick else None

        def on_bytes(data: bytes, topic=topic) -> None:
            try:
                self.bag.write(topic, time.time_ns(), data)
            except BagWriteError as exc:
                self.stop_on_write_error(exc)
                return
            if guard is not None and not self.plausible_tick(guard, topic, data):
                return
            if per_tick:
                self.check_gap(topic, data)
            if is_clock:
                self.on_clock(data)

        take = on_bytes if self.profile is None else self.profile.timed("take", topic, on_bytes)
        events = None
        if guard is not None:
            events = SubscriptionEventCallbacks(matched=lambda _i, g=guard: g.on_graph_change())
        self.subs[topic] = self.create_subscription(
            cls, topic, take, reader, raw=True, event_callbacks=events
        )
        if guard is not None:
            guard.sub = self.subs[topic]
        self.get_logger().debug(f"recording {topic} [{type_name}]")

    @staticmethod
    def _offered(q) -> dict:
        return qos_dict(
            _REL.get(q.reliability, "reliable"),
            _DUR.get(q.durability, "volatile"),
            int(q.depth),
            _HIST.get(q.history, "keep_last"),
        )

    def plausible_tick(self, guard: ownership.MatchGuard, topic: str, data: bytes) -> bool:
        """Whether a per-tick message may count for the recording's sim time and gaps: always
        while only the simulator publishes the topic; while another node does too (or a writer
        is not known yet), only a stamp after the last one and at most the simulator's writer
        history (``qos.LOCKSTEP_DEPTH`` ticks) ahead of it - anything else is rejected, counted
        and said (the message itself is in the bag: it was on the wire)."""
        if guard.admit() is True:
            return True
        stamp = cdr.leading_stamp_ns(data)
        last = self.gaps.last_ns.get(topic)
        if stamp is None or last is None:
            ok = stamp is not None and last is None and stamp < qos.LOCKSTEP_DEPTH * self.tick_ns
        else:
            ok = last < stamp <= last + qos.LOCKSTEP_DEPTH * self.tick_ns
        if not ok:
            who = ", ".join(sorted(guard.strangers)) or "a publisher not known yet"
            self.reject(
                topic,
                f"a stamp of {stamp} ns does not follow the last one ({last} ns) while {who} "
                f"also publishes on {topic}: not counted for the recording's time or gaps",
            )
        return ok

    def check_gap(self, topic: str, data: bytes) -> None:
        """Write a gap record into the bag at once when ticks of ``topic`` did not arrive."""
        stamp = cdr.leading_stamp_ns(data)
        gap = None if stamp is None else self.gaps.feed(topic, stamp)
        if gap is None:
            return
        self.counters[f"lost ticks {topic}"] += gap.lost
        self.guarded(self.bag.add_metadata, *gap.record(len(self.gaps.gaps)))
        self.get_logger().warning(f"gap in the recording: {gap.describe()}")

    # -- flushing -----------------------------------------------------------------------------
    def on_clock(self, data: bytes) -> None:
        ns = cdr.clock_ns(data)
        if ns is None:
            return
        self.recorded_clock_ns = ns
        self.set_sim_time_ns(ns)
        self.clocks_since_progress += 1
        if self.clocks_since_progress >= self.PROGRESS_EVERY:
            self.publish_progress()
        if self.last_flush_sim_ns is None:
            self.last_flush_sim_ns = ns
        elif ns - self.last_flush_sim_ns >= self.p["flush_sim_period_s"] * 1e9:
            self.flush()
            self.last_flush_sim_ns = ns

    #: how often the matched writers and the recorded sim time are reported if they changed
    REPORT_PERIOD_S = 0.5

    def housekeeping(self) -> None:
        """Each chore of ``self.chores`` whose period has passed since it last ran (a timer tick
        a little early still counts: periods are met to within 1 % of the shortest)."""
        now = time.monotonic()
        slack = 0.01 * min(c[0] for c in self.chores)
        for chore in self.chores:
            period, fn, last = chore
            if now - last >= period - slack:
                chore[2] = now
                fn()

    def report(self) -> None:
        """Twice a second: the matched writers (if they changed) and the progress."""
        self.publish_matched()
        self.publish_progress()

    def publish_progress(self) -> None:
        """Report how far the bag goes. The first report also says the recorder is ready: it is
        sent only once the parameters of the node publishing /clock (the sim) are in the bag, and
        sim_node waits for it before walking - a short run could otherwise end first."""
        if not self.ready_reported:
            if not self._clock_publishers_recorded():
                return
            self.ready_reported = True
        ns = max(self.recorded_clock_ns, 0)
        if ns == self.progress_sent_ns:
            return
        self.pub_progress.publish(cdr.CLOCK.pack(*divmod(ns, 1_000_000_000)))
        self.progress_sent_ns = ns
        self.clocks_since_progress = 0

    def publish_matched(self) -> None:
        """Report the writers the reader of each recorded topic has matched, if they changed."""
        counts = {topic: sub.get_publisher_count() for topic, sub in self.subs.items()}
        if counts == self.matched_sent:
            return
        self.pub_matched.publish(
            DiagnosticStatus(
                level=DiagnosticStatus.OK,
                name=self.get_fully_qualified_name(),
                message="writers matched by the reader of each recorded topic",
                values=[KeyValue(key=t, value=str(n)) for t, n in sorted(counts.items())],
            )
        )
        self.matched_sent = counts

    def _clock_publishers_recorded(self) -> bool:
        if not self.p["record_parameters"]:
            return True
        pubs = self.get_publishers_info_by_topic("/clock")
        return bool(pubs) and all(
            f"{i.node_namespace.rstrip('/')}/{i.node_name}" in self.params_done for i in pubs
        )

    def flush_if_due(self) -> None:
        # a chore run up to 1 % early still flushes (else the period would double)
        if time.monotonic() - self.last_flush_wall >= 0.99 * self.p["flush_period_s"]:
            self.flush()

    def flush(self) -> None:
        if self.bag.message_count == self.flushed_count or self.write_error is not None:
            return  # nothing new: no fsync
        self.flushed_count = self.bag.message_count
        if self.guarded(self.bag.flush):
            self.last_flush_wall = time.monotonic()
            self.counters["flushes"] += 1

    # -- a write that fails -------------------------------------------------------------------
    def guarded(self, fn, *args) -> bool:
        """Call a bag write; on failure stop recording (``stop_on_write_error``)."""
        try:
            fn(*args)
            return True
        except BagWriteError as exc:
            self.stop_on_write_error(exc)
            return False

    def stop_on_write_error(self, exc: BagWriteError) -> None:
        """Stop recording for good: no more subscriptions, one line, then exit (status 7 for no
        space, 1 for another write error) - what reached the disk stays readable."""
        if self.write_error is not None:
            return
        self.write_error = exc
        for sub in self.subs.values():
            self.destroy_subscription(sub)
        self.subs.clear()
        self.unusable.update(t for t, _ in self.get_topic_names_and_types())
        kind = "the disk is full or the file may not grow" if exc.no_space else "a write failed"
        self.get_logger().error(
            f"stopped recording: {kind}: {exc.strerror}; {self.bag.flushed_count} messages were "
            f"on disk at the last flush, {self.bag.message_count - self.bag.flushed_count} more "
            f"were written after it and may be lost; recover the bag with: walker_bag repair "
            f"{self.bag.dir}"
        )
        self.exit_code = exit_codes.DISK_FULL if exc.no_space else exit_codes.CRASH

    # -- parameters ---------------------------------------------------------------------------
    def fetch_parameters(self) -> None:
        for name, ns in self.get_node_names_and_namespaces():
            fqn = f"{ns.rstrip('/')}/{name}"
            if fqn in self.params_done or fqn in self.params_pending or name.startswith("_"):
                continue
            if fqn == self.get_fully_qualified_name():
                continue
            tries = self.params_tries.get(fqn, 0)
            if tries > 50:
                continue
            self.params_tries[fqn] = tries + 1
            lst = self.create_client(ListParameters, f"{fqn}/list_parameters")
            if not lst.service_is_ready():
                self.destroy_client(lst)
                continue
            get = self.create_client(GetParameters, f"{fqn}/get_parameters")
            self.params_pending[fqn] = (lst, get)
            fut = lst.call_async(ListParameters.Request())
            fut.add_done_callback(lambda f, fqn=fqn: self._got_names(fqn, f))

    def _got_names(self, fqn: str, fut) -> None:
        _, get = self.params_pending[fqn]
        names = list(fut.result().result.names) if fut.result() else []
        fut2 = get.call_async(GetParameters.Request(names=names))
        fut2.add_done_callback(lambda f: self._got_values(fqn, names, f))

    def _got_values(self, fqn: str, names: list[str], fut) -> None:
        lst, get = self.params_pending.pop(fqn)
        res = fut.result()
        if res is not None:
            raw = {n: parameter_value_to_python(v) for n, v in zip(names, res.values, strict=False)}
            values = {n: repr(v) for n, v in raw.items()}
            if self.write_error is None and self.guarded(
                self.bag.add_metadata, f"parameters:{fqn}", values
            ):
                self.params_done.add(fqn)
            if not self.scenario_attached and fqn == f"{qos.NAMESPACE}/sim" and raw.get("scenario"):
                # no scenario parameter of our own: store the one the simulator walks
                try:
                    self.attach_scenario(str(raw["scenario"]))
                except (OSError, ScenarioError) as exc:
                    self.get_logger().warning(f"cannot store the sim's scenario: {exc}")
        self.destroy_client(lst)
        self.destroy_client(get)
        if not self.ready_reported:
            self.publish_progress()

    # -- end ----------------------------------------------------------------------------------
    DIAGNOSTICS_QUIET = ("messages", "flushes")

    def diagnostic_values(self) -> dict[str, str]:
        return {
            "topics": str(len(self.subs)),
            "messages": str(self.bag.message_count),
            "bag": str(self.bag.dir),
        }

    def tail_gaps(self) -> None:
        """The run's end says how many ticks the sim simulated: per-tick messages the bag lacks
        after its last one are a gap too (a recorder cut off from the sim would otherwise end
        with a bag that looks whole, #20), and a bag without the run's end says so."""
        if self.run_end_ticks is None:
            self.bag.custom["run_end"] = (
                "not recorded: the run was stopped before its end, or its end never reached the "
                "recorder (the bag may lack the last messages)"
            )
            return
        status, why = self.run_end if self.run_end is not None else (0, "")
        self.bag.custom["run_end"] = (
            f"recorded: {why} (status {status}), {self.run_end_ticks} ticks"
        )
        last_ns = round((self.run_end_ticks - 1) * self.tick_ns)
        for topic in gaps.TICK_TOPICS:
            got = self.gaps.last_ns.get(topic)
            if got is not None and got >= last_ns - self.tick_ns / 2:
                continue
            start = got if got is not None else round(-self.tick_ns)
            lost = round((last_ns - start) / self.tick_ns)
            gap = gaps.Gap(topic, start, last_ns + round(self.tick_ns), lost)
            self.gaps.gaps.append(gap)
            self.counters[f"lost ticks {topic}"] += gap.lost
            self.guarded(self.bag.add_metadata, *gap.record(len(self.gaps.gaps)))
            self.get_logger().warning(f"gap at the end of the recording: {gap.describe()}")

    def on_shutdown(self) -> None:
        if self.write_error is None:
            self.tail_gaps()
        if self.gaps.gaps:
            self.bag.custom["recording_gaps"] = gaps.summary_text(self.gaps.gaps)
            if self.exit_code in (None, exit_codes.OK):
                self.exit_code = exit_codes.DATA_LOST
        try:
            meta = self.bag.close()
        except BagWriteError as exc:  # the summary or metadata.yaml did not fit
            self.stop_on_write_error(exc)
            return
        if meta is None:  # stopped on a failed write: said so already
            return
        counts = ", ".join(f"{t.name} {t.count}" for t in self.bag.topics.values())
        print(
            f"recorder: wrote {self.bag.message_count} messages on {len(self.bag.topics)} topics "
            f"to {self.bag.dir} ({meta.name} written): {counts}",
            flush=True,
        )
        if self.gaps.gaps:
            print(
                f"recorder: INCOMPLETE: {gaps.summary_text(self.gaps.gaps)} (gap records in the "
                "bag; walker_bag info lists them)",
                flush=True,
            )


def main(argv: list[str] | None = None) -> int:
    return run_node(RecorderNode, "recorder_node", argv)


if __name__ == "__main__":
    sys.exit(main())
