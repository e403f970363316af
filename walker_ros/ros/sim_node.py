"""sim_node: the hybrid-dynamics simulator of the simplest walker.

Publishes /clock, the joint states of each control tick, mid-stance, foot-strike and fall events,
the true terrain and markers; applies the hip torque, the push-off of the step commands and the
disturbances. In ``lockstep`` mode it advances a tick only when the torque for that tick has
arrived and waits at each mid-stance for that step's command, so results do not depend on
scheduling; in ``realtime`` mode it runs at ``real_time_factor`` with the latest command held and
counts late ones. If a controller stops answering for ``command_timeout_s`` (lockstep) the
simulator applies the safe fallback - zero hip torque (passive swing) and no push-off - reports it
on /diagnostics and resumes normal control as soon as answers arrive again.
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
    Disturbance,
    Fall,
    FootStrike,
    HipTorque,
    MidStance,
    StepCommand,
    Terrain,
)

from walker_ros.core.closed_loop import LoopConfig, initial_simulator
from walker_ros.core.hybrid_sim import FallEvent, Phase, WalkerSimulator
from walker_ros.core.initial_state import mid_stance_swing_state
from walker_ros.core.kinematics import FootTrack, pose
from walker_ros.core.scenario import ScenarioError, load_scenario
from walker_ros.core.sensors import SensorModel
from walker_ros.core.sim_runner import MidStanceReport, SimRunner, StrikeReport, TickRequest
from walker_ros.ros import fixed_cdr, qos
from walker_ros.ros.convert import TimeScale, joint_state_bytes, step_command_problem
from walker_ros.ros.markers import MarkerBytes
from walker_ros.ros.node_base import WalkerNode, run_node
from walker_ros.ros.params import (
    SENSOR_NOISE,
    STEP_LIMITS,
    TIME_SCALE,
    ConfigError,
    ParamSpec,
    check_step_limits,
)
from walker_ros.ros.paths import scenario_path, shipped_scenarios

EXIT_FELL = 3
REASK_S = 0.5  # lockstep: re-send the pending joint state after this long without its torque


class SimNode(WalkerNode):
    """The simulator node (see the module docstring)."""

    USES_KERNELS = True

    PARAMS = (
        ParamSpec(
            "scenario",
            "paper_2_changing_slope",
            "scenario file, or the name of a shipped one (config/scenarios/)",
        ),
        ParamSpec("steps", 0, "mid-stances to walk after step 0 (0: the scenario's)", (0, 10**7)),
        ParamSpec(
            "control",
            "scenario",
            "dclf: wait for step commands and torques; passive: none; scenario: its 'control'",
            choices=("scenario", "dclf", "passive"),
        ),
        ParamSpec("mode", "lockstep", "time synchronisation", choices=("lockstep", "realtime")),
        ParamSpec("real_time_factor", 1.0, "sim seconds per wall second (realtime)", (0.01, 100.0)),
        *TIME_SCALE,
        SENSOR_NOISE,
        ParamSpec("seed", 0, "seed of the sensor noise", (0, 2**31 - 1)),
        *STEP_LIMITS,
        ParamSpec("max_hip_torque", 100.0, "largest |hip torque| accepted", (0.0, 1e6)),
        ParamSpec("max_impulse", 0.5, "largest |disturbance impulse| accepted", (0.0, 10.0)),
        ParamSpec("marker_rate_hz", 30.0, "marker updates per sim second (0: none)", (0.0, 1000.0)),
        ParamSpec(
            "command_timeout_s",
            2.0,
            "lockstep: wall seconds to wait for a torque or step command; then the rest of "
            "that step is passive (zero hip torque, no push-off) (0: wait forever)",
            (0.0, 3600.0),
        ),
        ParamSpec(
            "recorder_lag_ticks",
            500,
            "lockstep: pause while the recorder (recorder_node) has written /clock more than this "
            "many ticks behind; keep it below the recorder's queue_depth (0: do not pace)",
            (0, qos.LOCKSTEP_DEPTH),
        ),
        ParamSpec("wait_for_nodes", [""], "node names that must be up before step 0"),
        ParamSpec(
            "recorder_node",
            "",
            "if set, wait until this node subscribes to every topic of the waited-for nodes",
        ),
        ParamSpec("start_timeout_s", 60.0, "give up if the graph is not up by then", (0.1, 3600.0)),
        ParamSpec("exit_when_done", True, "exit after the last step (status 0, 3 if it fell)"),
        ParamSpec(
            "on_fall",
            "stop",
            "stop: end the run (status 3); reset: restart at the gait of the current slope",
            choices=("stop", "reset"),
        ),
        ParamSpec(
            "ack_every_ticks",
            1000,
            "lockstep: every this many ticks wait until every subscriber (the recorder) has "
            "acknowledged the joint states, /clock and markers; at most their history depth, so "
            "a slow reader loses nothing (0: never wait)",
            (0, qos.LOCKSTEP_DEPTH),
        ),
    )

    def __init__(self) -> None:
        super().__init__("sim")
        p = self.p
        check_step_limits(p)
        path = scenario_path(p["scenario"])
        if not path.is_file():
            raise ConfigError(
                f"parameter 'scenario' = {p['scenario']!r}: no such file {path}; give a scenario "
                f"file or one of the shipped: {', '.join(shipped_scenarios())}"
            )
        try:
            scn = load_scenario(path)
        except ScenarioError as exc:
            raise ConfigError(f"parameter 'scenario' = {p['scenario']!r}: {exc}") from None
        if p["steps"]:
            scn = scn.with_overrides(steps=p["steps"])
        self.scn = scn
        self.scenario_file = str(path)
        self.controlled = (p["control"] if p["control"] != "scenario" else scn.control) == "dclf"
        self.ts = TimeScale.from_params(p)
        cfg = LoopConfig(
            control_rate_hz=p["control_rate_hz"],
            leg_length_m=p["leg_length_m"],
            gravity_m_s2=p["gravity_m_s2"],
        )
        sim = initial_simulator(scn, cfg)
        for d in scn.disturbances:
            sim.schedule_impulse_at_step(d.step, d.impulse)
        self.runner = SimRunner(sim, SensorModel(p["sensor_noise_std_rad"], p["seed"]), cfg.tick)
        self.feet = FootTrack()
        self.tau = 0.0
        self.req: TickRequest | None = None
        self.waiting: str | None = "start"  # start | command | torque | done | None (running)
        self.wait_since = time.monotonic()
        self.degraded: set[str] = set()  # controller inputs currently replaced by the fallback
        self.passive_step: int | None = None  # a step that runs passive after a timeout
        self.last_mid_step = -1
        self.late_ticks = 0
        self.late_commands = 0
        self.latest_torque: tuple[int, float] | None = None  # (tick, effort) of the last answer
        self.pending_js: bytes | None = None  # the joint state whose torque is awaited
        self.asked_at = 0.0
        self.marker_every = (
            max(1, round(p["control_rate_hz"] / p["marker_rate_hz"]))
            if p["marker_rate_hz"] > 0
            else 0
        )
        self.t_wall_start = math.nan
        self.marker_bytes = MarkerBytes(self.ts.leg_length_m)

        self.pub_clock = self.publisher(Clock, qos.CLOCK_TOPIC, qos.CLOCK)
        self.pub_js = self.publisher(JointState, qos.JOINT_STATES, qos.CONTROL)
        self.pub_mid = self.publisher(MidStance, qos.MID_STANCE, qos.EVENTS)
        self.pub_strike = self.publisher(FootStrike, qos.FOOT_STRIKE, qos.EVENTS)
        self.pub_fall = self.publisher(Fall, qos.FALL, qos.EVENTS)
        self.pub_terrain = self.publisher(Terrain, qos.TERRAIN, qos.EVENTS)
        self.pub_markers = self.publisher(MarkerArray, qos.MARKERS_TOPIC, qos.MARKERS)
        self.subscribe(
            HipTorque,
            qos.HIP_TORQUE,
            self.on_torque,
            qos.CONTROL,
            fast=(fixed_cdr.HIP_TORQUE.unpack, lambda v: self.torque_answer(*v[2:])),
        )
        self.subscribe(StepCommand, qos.STEP_COMMAND, self.on_step_command, qos.EVENTS)
        self.subscribe(Disturbance, qos.DISTURBANCE_TOPIC, self.on_disturbance, qos.DISTURBANCE)
        # Pacing on the recorder (lockstep): it reports the sim time of the last /clock written.
        self.recorded_tick = 0
        self.recorder_ready = False  # its first report: it has this node's parameters
        self.pace_recorder = bool(
            p["recorder_node"] and p["recorder_lag_ticks"] and p["mode"] == "lockstep"
        )
        if self.pace_recorder:
            self.subscribe(
                Clock,
                f"{p['recorder_node']}/{qos.RECORDED_CLOCK}",
                self.on_recorded_clock,
                qos.PROGRESS,
                fast=(fixed_cdr.CLOCK.unpack, lambda v: self.recorded(v[0] * 10**9 + v[1])),
            )
        self.start_timer = self.wall_timer(0.1, self.try_start)
        self.watchdog = self.wall_timer(0.05, self.check_timeout)
        if p["mode"] == "realtime":
            self.watchdog.cancel()
        self.get_logger().info(
            f"scenario {scn.name!r} ({self.scenario_file}): {scn.steps} steps, "
            f"{'DCLF control' if self.controlled else 'passive'}, {p['mode']}, "
            f"{p['control_rate_hz']:g} Hz; waiting for nodes {self.required_nodes()}"
        )

    # -- start --------------------------------------------------------------------------------
    def required_nodes(self) -> list[str]:
        names = [n for n in self.p["wait_for_nodes"] if n]
        if self.p["recorder_node"] and self.p["recorder_node"] not in names:
            names.append(self.p["recorder_node"])
        return names

    def graph_ready(self) -> bool:
        present = set(self.get_node_names())
        if not all(n in present for n in self.required_nodes()):
            return False
        mine = [self.pub_js, self.pub_mid, self.pub_strike, self.pub_terrain, self.pub_clock]
        for pub in mine:  # every known subscriber of my topics is matched
            if pub.get_subscription_count() < self.count_subscribers(pub.topic_name):
                return False
        if self.controlled:
            for topic in (qos.HIP_TORQUE, qos.STEP_COMMAND):
                if self.count_publishers(self.resolve_topic_name(topic)) < 1:
                    return False
        rec = self.p["recorder_node"]
        if rec:
            waited = set(self.required_nodes()) | {self.get_name()}
            for topic, _types in self.get_topic_names_and_types():
                pubs = {i.node_name for i in self.get_publishers_info_by_topic(topic)}
                if (pubs - {rec}) & waited:
                    subs = {i.node_name for i in self.get_subscriptions_info_by_topic(topic)}
                    if rec not in subs:
                        return False
        return True

    def try_start(self) -> None:
        if self.waiting != "start":
            return
        if not self.graph_ready() or (self.pace_recorder and not self.recorder_ready):
            if time.monotonic() - self.wait_since > self.p["start_timeout_s"]:
                missing = [n for n in self.required_nodes() if n not in self.get_node_names()]
                self.get_logger().error(
                    f"the graph did not come up within start_timeout_s = "
                    f"{self.p['start_timeout_s']} s (missing nodes: {missing or 'none'}, or "
                    "topics not matched yet, or no 'ready' report from the recorder); is every "
                    "node running with the same ROS_DOMAIN_ID?"
                )
                self.exit_code = 4
            return
        self.start_timer.cancel()
        self.get_logger().info("graph connected: walking")
        self.waiting = None
        self.t_wall_start = time.monotonic()
        self.handle_reports(self.runner.start())
        if self.p["mode"] == "realtime":
            period = self.ts.tick_seconds / self.p["real_time_factor"]
            self.rt_timer = self.wall_timer(period, self.realtime_tick)
        else:
            self.run_lockstep()

    # -- the lockstep loop --------------------------------------------------------------------
    def run_lockstep(self) -> None:
        """Advance until the next point where an answer is needed (or the run ends)."""
        while self.waiting is None and self.exit_code is None:
            if (
                self.pace_recorder
                and self.runner.next_tick - self.recorded_tick > self.p["recorder_lag_ticks"]
            ):
                self.counters["waits for the recorder"] += 1
                self.wait_for("recorder")  # it lags: the recorder's queue must not overflow
                return
            req = self.runner.tick_due()
            if req is not None:
                self.publish_tick(req)
                if self.controlled and self.passive_step != self.runner.sim.step:
                    self.wait_for("torque")
                    return
                self.tau = 0.0
            self.handle_reports(self.runner.advance(self.tau))

    def wait_for(self, what: str) -> None:
        self.waiting = what
        self.wait_since = time.monotonic()

    def resume(self, what: str) -> None:
        if what in self.degraded:
            self.degraded.discard(what)
            self.get_logger().info(f"{what} answers are back: normal control resumed")
            if not self.degraded:
                self.set_status(DiagnosticStatus.OK, "normal control")
        self.waiting = None
        self.run_lockstep()

    def on_recorded_clock(self, msg: Clock) -> None:
        self.recorded(msg.clock.sec * 10**9 + msg.clock.nanosec)

    def recorded(self, stamp_ns: int) -> None:
        self.recorder_ready = True
        self.recorded_tick = max(self.recorded_tick, self.ts.tick_of_ns(stamp_ns))
        if (
            self.waiting == "recorder"
            and self.runner.next_tick - self.recorded_tick <= self.p["recorder_lag_ticks"] // 2
        ):
            self.resume("recorder")

    def check_timeout(self) -> None:
        """The safe fallback: a controller that does not answer within ``command_timeout_s``
        makes the rest of the step passive (zero hip torque, no push-off); control is tried again
        at the next mid-stance, and resumes as soon as the answers come back."""
        what = self.waiting
        now = time.monotonic()
        if what == "recorder" and now - self.wait_since > max(5.0, self.p["command_timeout_s"]):
            self.pace_recorder = False
            self.get_logger().warning(
                "the recorder reported no progress for 5 s: walking on without waiting for it "
                "(the bag may miss joint states)"
            )
            self.set_status(DiagnosticStatus.WARN, "not pacing on the recorder (no progress)")
            self.resume("recorder")
            return
        if what not in ("torque", "command"):
            return
        if what == "torque" and self.pending_js is not None and now - self.asked_at >= REASK_S:
            # A controller that (re)started after the joint state went out never saw it (the
            # topic is volatile): ask again. Duplicates are harmless (same tick, same answer).
            self.pub_js.publish(self.pending_js)
            self.asked_at = now
            self.counters["joint states re-sent"] += 1
        limit = self.p["command_timeout_s"]
        if limit <= 0.0 or now - self.wait_since < limit:
            return
        self.counters[f"{what} timeouts"] += 1
        step = self.runner.sim.step
        detail = (
            f"no hip torque for tick {self.req.tick if self.req else '?'}"
            if what == "torque"
            else f"no step command for step {self.last_mid_step}"
        )
        msg = (
            f"{detail} within {limit} s: fallback, step {step} goes on passive (zero hip torque, "
            "no push-off); control resumes when the controller answers"
        )
        self.degraded.add(what)
        self.get_logger().warning(msg)
        self.set_status(DiagnosticStatus.WARN, msg)
        self.passive_step = step
        self.tau = 0.0
        self.runner.sim.push_off = 0.0
        self.waiting = None
        self.run_lockstep()

    # -- realtime -----------------------------------------------------------------------------
    def realtime_tick(self) -> None:
        if self.exit_code is not None or self.waiting == "done":
            return
        if self.req is not None:
            if self.controlled:
                t = self.latest_torque
                if t is None or t[0] != self.req.tick:
                    self.late_ticks += 1
                self.tau = t[1] if t is not None else 0.0
            while self.runner.sim.time < self.runner.tick_end and self.waiting != "done":
                self.handle_reports(self.runner.advance(self.tau))
                if self.exit_code is not None:
                    return
        if self.waiting == "done":
            return
        req = self.runner.tick_due()
        if req is not None:
            self.publish_tick(req)

    # -- output -------------------------------------------------------------------------------
    def publish_tick(self, req: TickRequest) -> None:
        self.req = req
        every = self.p["ack_every_ticks"]
        if every and self.p["mode"] == "lockstep" and req.tick % every == 0 and req.tick:
            # Back-pressure: a reader that lags more than the history depth would lose samples.
            for pub in (self.pub_js, self.pub_clock, self.pub_markers):
                if not pub.wait_for_all_acked(Duration(seconds=1.0)):
                    self.counters["acknowledgement waits timed out"] += 1
        ns = self.ts.tick_ns(req.tick)
        # The joint state first: the controllers start on it while /clock and markers go out.
        # Both go out as serialized bytes (fixed_cdr: the same bytes, without message objects).
        js = joint_state_bytes(ns, req.measured, self.tau)
        self.pub_js.publish(js)
        self.pending_js, self.asked_at = js, time.monotonic()
        self.pub_clock.publish(fixed_cdr.CLOCK.pack(*divmod(ns, 1_000_000_000)))
        if self.marker_every and req.tick % self.marker_every == 0:
            sim = self.runner.sim
            pz = pose(self.feet.stance_foot, sim.state, sim.slope_rad)
            self.pub_markers.publish(self.marker_bytes.encode(ns, pz, sim.slope_rad))

    def handle_reports(self, reports) -> None:
        for rep in reports:
            if isinstance(rep, MidStanceReport):
                self.on_mid_stance(rep)
            elif isinstance(rep, StrikeReport):
                self.on_strike(rep)
            elif isinstance(rep, FallEvent):
                self.on_fall(rep)

    def on_mid_stance(self, rep: MidStanceReport) -> None:
        ev, m = rep.event, rep.measured
        stamp = self.ts.stamp(ev.time)
        msg = MidStance(
            step=ev.step,
            tick=self.runner.next_tick,
            time=ev.time,
            theta_dot=m.theta_dot,
            phi=m.phi,
            phi_dot=m.phi_dot,
            impulse_applied=ev.impulse_applied,
            theta_dot_true=ev.state.theta_dot,
            hip_work_last_step=self.runner.sim.last_step_hip_work,
        )
        msg.header.stamp = stamp
        self.pub_terrain.publish(self._terrain(stamp, ev.step, ev.slope_rad))
        self.pub_mid.publish(msg)
        self.last_mid_step = ev.step
        every = max(1, self.scn.steps // 20)
        if ev.step % every == 0 or ev.step == self.scn.steps:
            self.get_logger().info(
                f"step {ev.step}/{self.scn.steps}: theta'_mid = {ev.state.theta_dot:.6f}, "
                f"slope {ev.slope_rad:.4f} rad"
            )
        if ev.step >= self.scn.steps:
            self.finish(0, "done")
            return
        if self.controlled and self.p["mode"] == "lockstep":
            self.passive_step = None  # try control again
            self.wait_for("command")

    @staticmethod
    def _terrain(stamp, step: int, slope: float) -> Terrain:
        t = Terrain(step=step, slope=slope)
        t.header.stamp = stamp
        return t

    def on_strike(self, rep: StrikeReport) -> None:
        ev = rep.event
        self.feet.on_strike(ev.before, ev.slope_rad)
        msg = FootStrike(
            step=ev.step,
            time=ev.time,
            phi_before=rep.phi_measured,
            stance_angle_to_gravity=rep.stance_angle_to_gravity_measured,
            theta_dot_before=ev.before.theta_dot,
            theta_dot_after=ev.after.theta_dot,
            push_off=ev.push_off,
            min_foot_clearance=ev.min_foot_clearance,
            phi_before_true=ev.before.phi,
        )
        msg.header.stamp = self.ts.stamp(ev.time)
        self.pub_strike.publish(msg)

    def on_fall(self, ev: FallEvent) -> None:
        msg = Fall(
            step=ev.step,
            time=ev.time,
            reason=ev.reason.value,
            theta=ev.state.theta,
            theta_dot=ev.state.theta_dot,
        )
        msg.header.stamp = self.ts.stamp(ev.time)
        self.pub_fall.publish(msg)
        text = f"the walker fell at step {ev.step}, t = {ev.time:.4f}: {ev.reason.value}"
        self.get_logger().error(text)
        self.set_status(DiagnosticStatus.ERROR, text)
        self.counters["falls"] += 1
        if self.p["on_fall"] == "reset" and ev.step + 1 < self.scn.steps:
            self.reset_after_fall(ev.step + 1)
            return
        self.finish(EXIT_FELL, text)

    def reset_after_fall(self, step: int) -> None:
        """Start again at mid-stance ``step`` in the gait of that step's slope, at the next tick
        boundary (sim time and tick numbers go on; pending step disturbances are kept)."""
        old = self.runner.sim
        slope = self.scn.terrain.slope_at_step(step)
        td, phi, phi_dot = mid_stance_swing_state(slope, None, 0.0005)
        sim = WalkerSimulator.at_mid_stance(td, phi, phi_dot, self.scn.terrain)
        sim.step = step
        sim.time = self.runner.tick_end
        sim.pending_step_impulses = dict(old.pending_step_impulses)
        self.runner.sim = sim
        self.tau = 0.0
        self.get_logger().warning(f"reset: walking again from mid-stance {step}")
        self.handle_reports(self.runner.start())

    def finish(self, code: int, why: str) -> None:
        self.waiting = "done"
        wall = time.monotonic() - self.t_wall_start
        sim_s = self.runner.sim.time * self.ts.seconds_per_unit
        self.counters["late ticks"] = self.late_ticks
        self.counters["late step commands"] = self.late_commands
        self.get_logger().info(
            f"finished ({why}): {self.last_mid_step} steps, {self.runner.next_tick} ticks, "
            f"{sim_s:.2f} s of sim in {wall:.2f} s wall (real-time factor {sim_s / wall:.2f})"
            + (f", {self.late_ticks} late ticks" if self.p["mode"] == "realtime" else "")
        )
        if code == 0:
            self.set_status(DiagnosticStatus.OK, f"finished: {why}")
        else:
            self.publish_diagnostics()
        for pub in (self.pub_mid, self.pub_strike, self.pub_fall, self.pub_terrain, self.pub_js):
            pub.wait_for_all_acked(Duration(seconds=2.0))
        if self.p["exit_when_done"]:
            self.exit_code = code

    def diagnostic_values(self) -> dict[str, str]:
        sim = self.runner.sim
        return {
            "step": str(self.last_mid_step),
            "tick": str(self.runner.next_tick),
            "sim time (s)": f"{sim.time * self.ts.seconds_per_unit:.4f}",
            "mode": self.p["mode"],
            "late ticks": str(self.late_ticks),
            "fallback active for": ", ".join(sorted(self.degraded)) or "none",
        }

    # -- input --------------------------------------------------------------------------------
    def on_torque(self, msg: HipTorque) -> None:
        self.torque_answer(msg.tick, msg.step, msg.swing_active, msg.effort)

    def torque_answer(self, tick: int, step: int, swing_active: bool, effort: float) -> None:
        if not math.isfinite(effort) or abs(effort) > self.p["max_hip_torque"]:
            self.reject(qos.HIP_TORQUE, f"effort {effort} outside +-{self.p['max_hip_torque']}")
            return
        self.latest_torque = (tick, effort)
        if self.waiting != "torque" or self.req is None:
            return
        if tick != self.req.tick:
            self.counters["old torque answers"] += 1
            return
        sim = self.runner.sim
        if step != sim.step or swing_active != (sim.phase is Phase.TO_STRIKE):
            self.counters["stale torque answers"] += 1  # computed before an event arrived
            return
        self.tau = effort
        self.resume("torque")

    def on_step_command(self, msg: StepCommand) -> None:
        p = self.p
        problem = step_command_problem(msg, p)
        if problem is not None:
            self.reject(qos.STEP_COMMAND, problem)
            return
        sim = self.runner.sim
        if p["mode"] == "realtime":
            if msg.step == sim.step and sim.phase is Phase.TO_STRIKE:
                sim.push_off = msg.push_off
            else:
                self.late_commands += 1
            return
        if self.waiting == "command" and msg.step == self.last_mid_step:
            sim.push_off = msg.push_off
            self.resume("command")
        else:
            self.counters["old step commands"] += 1

    def on_disturbance(self, msg: Disturbance) -> None:
        if not math.isfinite(msg.impulse) or abs(msg.impulse) > self.p["max_impulse"]:
            self.reject(
                qos.DISTURBANCE_TOPIC,
                f"impulse {msg.impulse} is not within +-{self.p['max_impulse']} (max_impulse)",
            )
            return
        if self.waiting == "done":
            self.reject(qos.DISTURBANCE_TOPIC, "the run has ended")
            return
        if msg.at_step:
            if msg.step <= self.last_mid_step:
                self.reject(
                    qos.DISTURBANCE_TOPIC,
                    f"step {msg.step} has already passed (last mid-stance {self.last_mid_step})",
                )
                return
            self.runner.sim.schedule_impulse_at_step(msg.step, msg.impulse)
            self.get_logger().info(f"impulse {msg.impulse:+g} scheduled at step {msg.step}")
        else:
            self.get_logger().info(
                f"impulse {msg.impulse:+g} applied now (t = {self.runner.sim.time:.4f})"
            )
            fall = self.runner.sim.apply_impulse_now(msg.impulse)
            if fall is not None:
                self.on_fall(fall)
        self.counters["disturbances applied"] += 1


def main(argv: list[str] | None = None) -> int:
    return run_node(SimNode, "sim_node", argv)


if __name__ == "__main__":
    sys.exit(main())
