"""sim_node: the hybrid-dynamics simulator of the simplest walker.

Publishes /clock, the joint states of each control tick, mid-stance, foot-strike and fall events,
the true terrain and markers; applies the hip torque, the push-off of the step commands and the
disturbances. The protocol - lockstep or realtime, waits, fallbacks, stale answers, the reset
after a fall - is ``walker_ros.core.sim.lockstep.SimProtocol``, the same code the in-process
``walker_sim`` runs; this node turns its outputs into messages and messages into its inputs.
"""

from __future__ import annotations

import math
import sys
import time

from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.duration import Duration
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from visualization_msgs.msg import MarkerArray
from walker_msgs.msg import (
    Contact,
    Disturbance,
    DisturbanceOutcome,
    Fall,
    FootStrike,
    HipTorque,
    MidStance,
    PushOff,
    RunEnd,
    StepCommand,
    Terrain,
)

from walker_ros import cdr, exit_codes
from walker_ros.core.dynamics.kinematics import FootTrack, pose
from walker_ros.core.sim.closed_loop import LoopConfig, initial_simulator
from walker_ros.core.sim.hybrid_sim import FallEvent
from walker_ros.core.sim.lockstep import (
    LATE_AFTER_EVENT_TICKS,
    Finished,
    MidStanceOut,
    Note,
    Output,
    ProtocolParams,
    Rejected,
    Resend,
    SimProtocol,
    TickOut,
)
from walker_ros.core.sim.lockstep import (
    DisturbanceOutcome as CoreOutcome,
)
from walker_ros.core.sim.runner import ContactReport, SimRunner, StrikeReport
from walker_ros.core.sim.sensors import SensorModel
from walker_ros.ros import convert, node_params, qos
from walker_ros.ros.convert import TimeScale, joint_state_bytes, step_command_problem
from walker_ros.ros.markers import MarkerBytes
from walker_ros.ros.node_base import WalkerNode
from walker_ros.ros.ownership import OWNERS
from walker_ros.ros.params import (
    check_step_limits,
)
from walker_ros.ros.paths import scenario_param
from walker_ros.ros.process import run_node

LEVELS = {
    "info": DiagnosticStatus.OK,
    "warn": DiagnosticStatus.WARN,
    "error": DiagnosticStatus.ERROR,
}
#: how often the sim looks whether its graph is up: every START_POLL_S for the first
#: START_POLL_FAST_S (a launcher's stack is up in 1-3 s), then every START_POLL_SLOW_S
START_POLL_S, START_POLL_FAST_S, START_POLL_SLOW_S = 0.1, 10.0, 0.5
ACK_WAIT_S = 1.0  # lockstep back-pressure: at most this long for the readers' acknowledgements


class SimNode(WalkerNode):
    """The simulator node (see the module docstring)."""

    COMPILED = ("walker_ros.core.dynamics.kernel",)
    USE_SIM_TIME = None  # the simulator is the clock: its stamps are the sim time it publishes
    CLOCK_FROM_MESSAGES = False
    FOLLOWS_RUN_END = False  # it ends the run: walker_msgs/RunEnd

    PARAMS = node_params.SIM

    def __init__(self, cli_args: list[str] | None = None) -> None:
        super().__init__("sim", cli_args=cli_args)
        p = self.p
        check_step_limits(p)
        scn, path = scenario_param(p["scenario"])
        if p["steps"]:
            scn = scn.with_overrides(steps=p["steps"])
        self.scn = scn
        self.scenario_file = str(path)
        controlled = (p["control"] if p["control"] != "scenario" else scn.control) == "dclf"
        self.ts = TimeScale.from_params(p)
        self.si = self.ts.joints(p["foot_mass_kg"])  # joint states in rad/s and N m
        cfg = LoopConfig(
            control_rate_hz=p["control_rate_hz"],
            leg_length_m=p["leg_length_m"],
            gravity_m_s2=p["gravity_m_s2"],
        )
        runner = SimRunner(
            initial_simulator(scn, cfg),
            SensorModel(  # the scenario's noise keys, if it has them, else the parameters
                p["sensor_noise_std_rad"]
                if scn.sensor_noise_std_rad is None
                else scn.sensor_noise_std_rad,
                p["seed"] if scn.sensor_noise_seed is None else scn.sensor_noise_seed,
            ),
            cfg.tick,
        )
        lockstep = p["mode"] == "lockstep"
        timing = p["push_off_timing"]
        at_contact = scn.push_off_at_contact if timing == "scenario" else timing == "contact"
        self.proto = SimProtocol(
            runner,
            ProtocolParams(
                steps=scn.steps,
                controlled=controlled,
                realtime=not lockstep,
                command_timeout_s=p["command_timeout_s"],
                first_answer_timeout_s=p["start_timeout_s"],
                recorder_lag_ticks=p["recorder_lag_ticks"] if p["recorder_node"] else 0,
                max_hip_torque=p["max_hip_torque"],
                max_impulse=p["max_impulse"],
                max_steps_ahead=p["disturbance_max_steps_ahead"],
                on_fall=p["on_fall"],
                flat_slope_threshold_rad=cfg.supervisor.flat_slope_threshold_rad,
                push_off_at_contact=at_contact,
                push_off_max=p["push_off_max"],
                swing_planner=scn.swing_planner,
            ),
            self.emit,
            time.monotonic,
            self.counters,
        )
        if p["on_fall"] == "reset":
            # a reset starts again in the gait of its step's slope (initial_state): the passive
            # branch and the nominal gait's solver loaded now, not at the fall (a realtime tick)
            from walker_ros.core.gait import nominal_gait, poincare

            poincare.prepare()
            nominal_gait.prepare()
        self.feet = FootTrack()
        self.pending_js: bytes | None = None  # the joint state whose torque is awaited
        self.marker_every = (
            max(1, round(p["control_rate_hz"] / p["marker_rate_hz"]))
            if p["marker_rate_hz"] > 0
            else 0
        )
        self.ack_every = p["ack_every_ticks"] if lockstep else 0
        self.t_wall_start = math.nan
        self.start_since = time.monotonic()
        self.marker_bytes = MarkerBytes(self.ts.leg_length_m)

        self.pub_clock = self.publisher(Clock, qos.CLOCK_TOPIC, qos.CLOCK)
        self.pub_js = self.publisher(JointState, qos.JOINT_STATES, qos.CONTROL)
        self.pub_mid = self.publisher(MidStance, qos.MID_STANCE, qos.EVENTS)
        self.pub_strike = self.publisher(FootStrike, qos.FOOT_STRIKE, qos.EVENTS)
        self.pub_contact = self.publisher(Contact, qos.CONTACT, qos.EVENTS)
        self.pub_fall = self.publisher(Fall, qos.FALL, qos.EVENTS)
        self.pub_terrain = self.publisher(Terrain, qos.TERRAIN, qos.EVENTS)
        self.pub_markers = self.publisher(MarkerArray, qos.MARKERS_TOPIC, qos.MARKERS)
        self.pub_outcome = self.publisher(DisturbanceOutcome, qos.DISTURBANCE_OUTCOME, qos.EVENTS)
        self.pub_run_end = self.publisher(RunEnd, qos.RUN_END, qos.EVENTS)
        self.subscribe(
            HipTorque,
            qos.HIP_TORQUE,
            self.on_torque,
            qos.CONTROL,
            fast=(cdr.HIP_TORQUE.unpack, lambda v: self.torque_answer(*v[2:])),
        )
        self.subscribe(StepCommand, qos.STEP_COMMAND, self.on_step_command, qos.EVENTS)
        if self.proto.p.push_off_at_contact:
            self.subscribe(PushOff, qos.PUSH_OFF, self.on_push_off, qos.EVENTS)
        # KEEP_ALL: a flood is never dropped here unseen (each push is applied or rejected and
        # counted); a publisher faster than the sim takes them is held back by its own history.
        self.in_disturbance = False  # its notes are logged throttled (a flood, one line a push)
        self.subscribe(
            Disturbance, qos.DISTURBANCE_TOPIC, self.on_disturbance, qos.DISTURBANCE_READER
        )
        recorder_name = p["recorder_node"].rstrip("/").rsplit("/", 1)[-1]  # its reports' owner
        if self.proto.pace_recorder:  # it reports the sim time of the last /clock it wrote
            self.subscribe(
                Clock,
                f"{p['recorder_node']}/{qos.RECORDED_CLOCK}",
                self.on_recorded_clock,
                qos.PROGRESS,
                fast=(cdr.CLOCK.unpack, lambda v: self.recorded(v[0] * 1_000_000_000 + v[1])),
                owner=recorder_name,
            )
        # the writers the recorder's readers have matched (its graph and ours may differ)
        self.recorder_matched: dict[str, int] = {}
        if p["recorder_node"]:
            self.subscribe(
                DiagnosticStatus,
                f"{p['recorder_node']}/{qos.MATCHED_WRITERS}",
                self.on_recorder_matched,
                qos.PROGRESS,
                owner=recorder_name,
            )
        self.start_timer = self.wall_timer(START_POLL_S, self.try_start)
        self.start_poll_slow = False
        self.watchdog = None  # lockstep: the protocol's timeouts, checked once the run started

    def ready_details(self) -> str:
        p, scn = self.p, self.scn
        return (
            f"scenario {scn.name!r} ({self.scenario_file}): {scn.steps} steps, "
            f"{'DCLF control' if self.proto.p.controlled else 'passive'}, {p['mode']}, push-off at "
            f"{'contact' if self.proto.p.push_off_at_contact else 'mid-stance'}, "
            f"{p['control_rate_hz']:g} Hz; waiting for nodes {self.required_nodes()}"
        )

    # -- start --------------------------------------------------------------------------------
    #: nodes only a controlled run needs: a passive run does not wait for them
    CONTROLLERS = ("dclf_controller", "swing_controller")

    def required_nodes(self) -> list[str]:
        names = [n for n in self.p["wait_for_nodes"] if n]
        if not self.proto.p.controlled:
            names = [n for n in names if n not in self.CONTROLLERS]
        if self.p["recorder_node"] and self.p["recorder_node"] not in names:
            names.append(self.p["recorder_node"])
        return names

    def try_start(self) -> None:
        # the controllers' outputs (each node creates its publishers after its start-up work, e.g.
        # the supervisor continuing the passive-gait branch it looks up)
        # (in a passive run too: the bag must hold every waited-for node's output for every step)
        waited = set(self.required_nodes())
        needed = [t for t, owner in OWNERS.items() if owner in waited and owner != "sim"]
        if not (self.proto.p.controlled and self.proto.p.push_off_at_contact):
            needed = [t for t in needed if t != qos.PUSH_OFF]
        ready = self.graph_ready(
            self.required_nodes(),
            [
                self.pub_js,
                self.pub_mid,
                self.pub_strike,
                self.pub_contact,
                self.pub_terrain,
                self.pub_clock,
            ],
            needed,
            self.p["recorder_node"],
            self.recorder_matched,
        )
        if not ready or (self.proto.pace_recorder and not self.proto.recorder_ready):
            waited_s = time.monotonic() - self.start_since
            if waited_s > START_POLL_FAST_S and not self.start_poll_slow:
                # a graph not up after START_POLL_FAST_S waits for someone (a node started by
                # hand): look twice a second, not ten times (the idle CPU of a waiting sim)
                self.start_timer.cancel()
                self.start_timer = self.wall_timer(START_POLL_SLOW_S, self.try_start)
                self.start_poll_slow = True
            if waited_s > self.p["start_timeout_s"]:
                missing = [n for n in self.required_nodes() if n not in self.get_node_names()]
                self.get_logger().error(
                    f"the graph did not come up within start_timeout_s = "
                    f"{self.p['start_timeout_s']} s (missing nodes: {missing or 'none'}, or "
                    "topics not matched yet, or no 'ready' report from the recorder, or the "
                    "recorder not matched to every writer); is every node running with the "
                    "same ROS_DOMAIN_ID?"
                )
                self.exit_code = exit_codes.START_TIMEOUT
            return
        self.start_timer.cancel()
        self.get_logger().info("graph connected: walking")
        self.t_wall_start = time.monotonic()
        self.proto.start()
        if not self.proto.p.realtime:
            self.watchdog = self.wall_timer(0.05, self.proto.check_timeouts)
        else:
            if self.p["realtime_priority"]:
                self.raise_priority(self.p["realtime_priority"])
            period = self.ts.tick_seconds / self.p["real_time_factor"]
            self.rt_timer = self.wall_timer(period, self.proto.realtime_tick)

    def raise_priority(self, priority: int) -> None:
        """SCHED_FIFO for every thread of this process (the executor's, the middleware's): a
        realtime tick then preempts ordinary processes instead of waiting for a time slice. Not
        permitted (no root, no CAP_SYS_NICE): said once, and the run goes on as it is."""
        import os

        try:
            param = os.sched_param(priority)
            for tid in os.listdir("/proc/self/task"):
                os.sched_setscheduler(int(tid), os.SCHED_FIFO, param)
        except (OSError, AttributeError) as exc:
            self.get_logger().warning(
                f"realtime_priority {priority}: cannot use SCHED_FIFO here ({exc}); walking "
                "with the normal scheduler"
            )
            return
        self.get_logger().info(f"walking with SCHED_FIFO priority {priority}")

    # -- the protocol's outputs as messages ---------------------------------------------------
    def emit(self, out: Output) -> None:
        if isinstance(out, TickOut):
            self.publish_tick(out)
        elif isinstance(out, MidStanceOut):
            self.publish_mid_stance(out)
        elif isinstance(out, ContactReport):
            self.pub_contact.publish(convert.contact_msg(self.ts, out))
        elif isinstance(out, StrikeReport):
            self.feet.on_strike(out.event.before, out.event.slope_rad)
            self.pub_strike.publish(convert.foot_strike_msg(self.ts, out))
        elif isinstance(out, FallEvent):
            self.pub_fall.publish(convert.fall_msg(self.ts, out))
        elif isinstance(out, CoreOutcome):
            self.pub_outcome.publish(convert.disturbance_outcome_msg(self.ts, out))
        elif isinstance(out, Resend):
            if self.pending_js is not None:
                self.pub_js.publish(self.pending_js)
        elif isinstance(out, Note):
            log = self.get_logger()  # one call site per severity (rclpy requires it)
            if self.in_disturbance and out.level == "info":  # accepted pushes: a flood is possible
                n = self.counters["disturbances applied"]  # counted before the note is emitted
                log.info(f"{out.text} ({n} accepted so far)", throttle_duration_sec=2.0)
            elif out.level == "error":
                log.error(out.text)
            elif out.level == "warn":
                log.warning(out.text)
            else:
                log.info(out.text)
            if out.status is not None:
                self.set_status(LEVELS[out.status[0]], out.status[1])
        elif isinstance(out, Finished):
            self.finish(out)

    def publish_tick(self, out: TickOut) -> None:
        req = out.request
        if self.ack_every and req.tick % self.ack_every == 0 and req.tick:
            # Back-pressure: a reader that lags more than the history depth would lose samples.
            # One deadline for the three (a stopped reader blocks the sim 1 s, not 3 s, before
            # the recorder's timeout can see it: the protocol's clock does not run meanwhile).
            deadline = time.monotonic() + ACK_WAIT_S
            for pub in (self.pub_js, self.pub_clock, self.pub_markers):
                left = max(0.0, deadline - time.monotonic())
                if not pub.wait_for_all_acked(Duration(seconds=left)):
                    self.counters["acknowledgement waits timed out"] += 1
        ns = self.ts.tick_ns(req.tick)
        # The joint state first: the swing controller starts on it while the sim publishes
        # /clock (no walker node reads /clock - each follows the stamps it takes - so nothing
        # waits for the clock to reach tick N first; the recorder takes both). Serialized bytes
        # (walker_ros.cdr: the same bytes, no message objects).
        self.set_sim_time_ns(ns)
        js = joint_state_bytes(ns, req.measured, out.previous_tau, self.si)
        self.pub_js.publish(js)
        self.pending_js = js
        self.pub_clock.publish(cdr.CLOCK.pack(*divmod(ns, 1_000_000_000)))
        if self.marker_every and req.tick % self.marker_every == 0:
            pz = pose(self.feet.stance_foot, req.state, out.slope_rad)
            self.pub_markers.publish(self.marker_bytes.encode(ns, pz, out.slope_rad))

    def publish_mid_stance(self, out: MidStanceOut) -> None:
        ev = out.report.event
        self.pub_terrain.publish(convert.terrain_msg(self.ts, ev))
        self.pub_mid.publish(convert.mid_stance_msg(self.ts, out))
        every = max(1, self.scn.steps // 20)
        if ev.step % every == 0 or ev.step == self.scn.steps:
            self.get_logger().info(
                f"step {ev.step}/{self.scn.steps}: theta'_mid = {ev.state.theta_dot:.6f}, "
                f"slope {ev.slope_rad:.4f} rad"
            )

    def finish(self, out: Finished) -> None:
        wall = time.monotonic() - self.t_wall_start
        runner = self.proto.runner
        sim_s = runner.sim.time * self.ts.seconds_per_unit
        realtime = self.proto.p.realtime
        self.get_logger().info(
            f"finished ({out.why}): {self.proto.last_mid_step} steps, {runner.next_tick} ticks, "
            f"{sim_s:.2f} s of sim in {wall:.2f} s wall (real-time factor {sim_s / wall:.2f})"
            + (
                f", {self.proto.late_ticks} late ticks ({self.proto.late_ticks_after_event} of "
                f"them within {LATE_AFTER_EVENT_TICKS} ticks after a mid-stance or strike)"
                if realtime
                else ""
            )
        )
        if out.code == 0:
            self.diag_level, self.diag_message = DiagnosticStatus.OK, f"finished: {out.why}"
        # the run's last status with its final counters, always (a reader that lagged - a stopped
        # recorder - may have lost an earlier one), acknowledged like the events below
        self.publish_diagnostics()
        for pub in (
            self._diag_pub,
            self.pub_mid,
            self.pub_contact,
            self.pub_strike,
            self.pub_fall,
            self.pub_terrain,
            self.pub_js,
            self.pub_outcome,
        ):
            pub.wait_for_all_acked(Duration(seconds=2.0))
        # then the end itself (every node of the run ends on it, the recorder after what it
        # still has queued), sent only once everything before it was acknowledged
        end = RunEnd(steps=max(self.proto.last_mid_step, 0), ticks=runner.next_tick)
        end.status, end.reason = out.code, out.why
        end.header.stamp = self.get_clock().now().to_msg()
        self.pub_run_end.publish(end)
        self.pub_run_end.wait_for_all_acked(Duration(seconds=2.0))
        if self.p["exit_when_done"]:
            self.exit_code = out.code

    def diagnostic_values(self) -> dict[str, str]:
        proto = self.proto
        return {
            "step": str(proto.last_mid_step),
            "tick": str(proto.runner.next_tick),
            "sim time (s)": f"{proto.runner.sim.time * self.ts.seconds_per_unit:.4f}",
            "mode": self.p["mode"],
            "late ticks": str(proto.late_ticks),
            "fallback active for": ", ".join(sorted(proto.degraded)) or "none",
        }

    # -- messages as the protocol's inputs ------------------------------------------------------
    def on_torque(self, msg: HipTorque) -> None:
        self.torque_answer(msg.tick, msg.step, msg.swing_active, msg.effort)

    def torque_answer(self, tick: int, step: int, swing_active: bool, effort_n_m: float) -> None:
        try:  # the protocol takes the model's torque (m g l), as walker_sim's (SiJoints.as_applied)
            self.proto.torque_answer(tick, step, swing_active, self.si.torque_from_si(effort_n_m))
        except Rejected as exc:
            self.reject(qos.HIP_TORQUE, str(exc))

    def on_step_command(self, msg: StepCommand) -> None:
        problem = step_command_problem(msg, self.p)
        if problem is not None:
            self.reject(qos.STEP_COMMAND, problem)
            return
        self.proto.step_command(
            msg.step, msg.push_off, (msg.phi_strike, msg.theta_dot_mid, msg.slope_est)
        )

    def on_push_off(self, msg: PushOff) -> None:
        try:
            self.proto.push_off_answer(msg.step, msg.push_off)
        except Rejected as exc:
            self.reject(qos.PUSH_OFF, str(exc))

    def on_disturbance(self, msg: Disturbance) -> None:
        self.in_disturbance = True
        try:
            self.proto.disturbance(msg.impulse, msg.at_step, msg.step, msg.request_id)
        except Rejected as exc:
            self.reject(qos.DISTURBANCE_TOPIC, str(exc))
        finally:
            self.in_disturbance = False

    def on_recorder_matched(self, msg: DiagnosticStatus) -> None:
        counts = {}
        for kv in msg.values:
            try:
                counts[kv.key] = int(kv.value)
            except ValueError:
                self.reject(qos.MATCHED_WRITERS, f"matched writers of {kv.key!r} not a count")
                return
        self.recorder_matched = counts

    def on_recorded_clock(self, msg: Clock) -> None:
        self.recorded(msg.clock.sec * 1_000_000_000 + msg.clock.nanosec)

    def recorded(self, stamp_ns: int) -> None:
        self.proto.recorded(self.ts.tick_of_ns(stamp_ns))


def main(argv: list[str] | None = None) -> int:
    return run_node(SimNode, "sim_node", argv)


if __name__ == "__main__":
    sys.exit(main())
