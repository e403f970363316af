"""The simulator's side of the control protocol: lockstep and realtime, waits, fallbacks, stale
answers, disturbances and the reset after a fall.

Both the ROS ``sim_node`` and the in-process ``closed_loop.run_scenario`` drive the walker through
this one class, so the stack and ``walker_sim`` give the same numbers by construction. The
protocol reads no clock and sends no message: it is fed inputs (torque answers, step commands,
disturbances, the recorder's progress, timer ticks) and ``emit``s outputs, in order, that the
caller turns into messages (the node) or into calls of the controllers (the in-process loop):

- ``TickOut``: a control tick starts; its joint state goes out and a torque is due (lockstep:
  the simulator waits for it before integrating the tick);
- ``MidStanceOut``: mid-stance k was reached (lockstep: the simulator waits for step k's command,
  i.e. its push-off, before going on);
- ``ContactReport`` (``push_off_at_contact``): the swing foot of step k touched the ground, both
  feet are down and the impact waits (lockstep) for step k's push-off answer, chosen with the
  ground just measured; realtime, or a step already on the fallback, takes the push-off of the
  mid-stance command at once;
- ``StrikeReport`` (a heel strike), ``FallEvent`` (a fall);
- ``Resend``: the awaited torque is overdue: send the tick's joint state again (a controller that
  restarted never saw it);
- ``DisturbanceOutcome``: what became of a disturbance request - scheduled for a step, applied
  (at a mid-stance or on arrival, with its step, time and impulse), refused (and why), or dropped
  because the run ended before its step; the node publishes each one, so the bag holds it;
- ``Note``: something to log, and the node's status to set;
- ``Finished``: the run is over (status 0, or ``EXIT_FELL``).

Rules (the README's lockstep section):

- answers are matched to what was asked: a torque for another tick is *old*; a torque computed
  with another plan (its step) or before its step's strike was seen (its ``swing_active``) is
  *stale* - both are counted and ignored, the controller answers again when it knows more;
- until a controller has answered once, the simulator waits for it up to
  ``first_answer_timeout_s`` (a graph started node by node may still be discovering itself);
- a swing controller that does not answer a torque within ``command_timeout_s`` is replaced for
  the rest of the step by the feed-forward of the plan it holds (``late_tick_torque``, as a late
  realtime tick; the step command's push-off is kept); a DCLF controller that sends no step
  command, or a step without a plan, goes passive (zero hip torque, no push-off). Why not passive
  for both: with the ``clearance`` swing, a swing leg let go mid-swing falls on its own weight
  and the walker falls in about one kill phase in six (measured in process, every third tick of
  a step: 15 of 83 phases fell, none with the plan's feed-forward). Control is tried again at the
  next mid-stance and resumes with the first answer;
- a push-off answer that does not come within ``command_timeout_s`` of its contact is replaced by
  the push-off of step k's mid-stance command (the fallback); an answer for another step, or one
  that comes when no contact waits, is *old* (counted, ignored);
- in lockstep the simulator pauses while the recorder is more than ``recorder_lag_ticks`` behind
  (its queue must not overflow); after ``recorder_timeout_s`` without progress it walks on in
  windows of ``recorder_lag_ticks`` (one per ``check_timeouts``) and paces on the recorder again
  as soon as it reports progress;
- realtime: one tick per call of ``realtime_tick`` with that tick's torque answer; a tick whose
  answer is late takes the plan's torque (``late_tick_torque``); late ticks are counted per step
  (``MidStanceOut.late_ticks_last_step``), late step commands in total.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

from walker_ros.core.control.swing_constraint import start_swing_state
from walker_ros.core.control.swing_control import (
    SwingReference,
    feedforward_torque,
    make_plan,
    time_to_strike,
)
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.core.gait.initial_state import mid_stance_swing_state
from walker_ros.core.sim.hybrid_sim import FallEvent, Phase
from walker_ros.core.sim.protocol_params import ProtocolParams
from walker_ros.core.sim.runner import (
    ContactReport,
    MidStanceReport,
    SimRunner,
    StrikeReport,
    TickRequest,
)

EXIT_DONE = 0
EXIT_FELL = 3

WAIT_START = "start"
WAIT_TORQUE = "torque"
WAIT_COMMAND = "command"
WAIT_RECORDER = "recorder"
WAIT_PUSH_OFF = "push_off"
DONE = "done"
#: realtime: a late tick this many ticks or fewer after a mid-stance or a strike is counted as
#: one after a step event too (``late_ticks_after_event``): the step's handlers - estimator,
#: supervisor, DCLF, the swing plan - run then, on the loop's executor when it is composed
LATE_AFTER_EVENT_TICKS = 5


class Rejected(ValueError):
    """An input that cannot be used; the message says why (the caller counts and logs it)."""


@dataclass(frozen=True)
class TickOut:
    request: TickRequest
    previous_tau: float  # the torque held over the tick before (the joint state's effort)
    slope_rad: float  # slope under the stance foot at the tick


@dataclass(frozen=True)
class MidStanceOut:
    report: MidStanceReport
    next_tick: int  # index of the next tick to start
    hip_work_last_step: float  # |hip work| of the step that ended here (m g l)
    late_ticks_last_step: int = 0  # realtime: ticks since the previous mid-stance whose torque
    # answer had not come by the tick's end: the plan's torque applied
    hip_work_positive_last_step: float = 0.0  # W+ of that step (m g l, energy.py)
    hip_work_negative_last_step: float = 0.0  # W- (<= 0) of that step


@dataclass(frozen=True)
class Resend:
    tick: int


@dataclass(frozen=True)
class Note:
    level: str  # "info", "warn" or "error"
    text: str
    status: tuple[str, str] | None = None  # (level, message) the node's status becomes


@dataclass(frozen=True)
class Finished:
    code: int
    why: str


SCHEDULED = "scheduled"
APPLIED = "applied"
REFUSED = "refused"
DROPPED = "dropped"


@dataclass(frozen=True)
class DisturbanceOutcome:
    """What the simulator did with one disturbance request (``request_id`` as the sender gave it).

    ``step``: the mid-stance it is (to be) applied at, or for one applied on arrival the step
    during which it was (after mid-stance ``step``); ``time``: dimensionless sim time of the
    decision or of the application."""

    request_id: int
    status: str  # SCHEDULED | APPLIED | REFUSED | DROPPED
    impulse: float
    at_step: bool
    step: int
    time: float
    reason: str = ""


Output = (
    TickOut
    | MidStanceOut
    | ContactReport
    | StrikeReport
    | FallEvent
    | Resend
    | DisturbanceOutcome
    | Note
    | Finished
)


class SimProtocol:
    """See the module docstring. ``clock()`` is a monotonic wall clock in seconds (timeouts only;
    the in-process loop, which never times out, passes none)."""

    def __init__(
        self,
        runner: SimRunner,
        params: ProtocolParams,
        emit: Callable[[Output], None],
        clock: Callable[[], float] = lambda: 0.0,
        counters: Counter | None = None,
    ) -> None:
        self.runner = runner
        self.p = params
        self.emit = emit
        self.clock = clock
        self.counters: Counter[str] = counters if counters is not None else Counter()
        self.tau = 0.0  # torque held over the current tick
        self.req: TickRequest | None = None  # the tick whose torque is awaited / held
        self.waiting: str | None = WAIT_START
        self.wait_since = clock()
        self.asked_at = 0.0
        self.degraded: set[str] = set()  # controller inputs currently replaced by the fallback
        self.passive_step: int | None = None  # a step that runs passive after a timeout
        self.feedforward_step: int | None = None  # a step on its plan's feed-forward (timeout)
        # lockstep: the inputs of the step command taken (step, phi_strike, theta'_mid, slope),
        # for the plan of a torque timeout
        self.plan_inputs: tuple[int, float, float, float] | None = None
        self.last_mid_step = -1
        self.late_ticks = 0
        self.late_commands = 0
        self.late_push_offs = 0
        # realtime: the latest answer (tick, step, swing_active, effort), the plan of the step in
        # progress as the swing controller makes it (step, mid-stance time, plan), the measured
        # state at the last mid-stance, and the late ticks since it
        self.latest_torque: tuple[int, int, bool, float] | None = None
        self.rt_plan: tuple[int, float, SwingReference] | None = None
        self.rt_mid: tuple[int, float, WalkerState] | None = None
        self.late_ticks_step = 0
        self.late_ticks_after_event = 0  # of late_ticks: those just after a mid-stance or strike
        self.event_tick = -LATE_AFTER_EVENT_TICKS - 1  # the tick of the last one
        self.impulse_per_step: dict[int, float] = {}  # total |impulse| accepted, by step
        self.recorded_tick = 0
        self.recorder_ready = False  # the recorder's first report
        # requests scheduled at a step and not applied yet: step -> [(request id, impulse)]
        self.requested: dict[int, list[tuple[int, float]]] = {}
        self.answered: set[str] = set()  # the waits a controller has answered at least once
        self.pace_recorder = params.recorder_lag_ticks > 0 and not params.realtime
        # a recorder that made no progress for recorder_timeout_s: the recorded tick it stalled
        # at; meanwhile the sim walks on in windows of recorder_lag_ticks from stall_base_tick,
        # returning to the executor between them so that the recorder's next report is seen
        self.recorder_stalled_at: int | None = None
        self.stall_base_tick = 0
        # when the recorder last reported progress, and when it last fell behind after having
        # everything: recorder_timeout_s counts from the later of the two, so time the sim spent
        # blocked elsewhere (e.g. waiting for DDS acknowledgements) while the recorder was silent
        # counts as time without progress
        self.recorder_progress_at = self.wait_since
        self.recorder_behind_since = self.wait_since
        runner.sim.pause_at_contact = params.push_off_at_contact and params.controlled

    # -- running ----------------------------------------------------------------------------
    def start(self) -> None:
        """Report mid-stance 0 and, in lockstep, walk until the first answer is needed."""
        self.waiting = None
        self._handle(self.runner.start())
        if not self.p.realtime:
            self._run()

    def _run(self) -> None:
        """Lockstep: advance until the next point where an answer is needed (or the run ends)."""
        while self.waiting is None:
            if (
                self.pace_recorder
                and self.runner.next_tick - max(self.recorded_tick, self.stall_base_tick)
                > self.p.recorder_lag_ticks
            ):
                self.counters["waits for the recorder"] += 1
                self._wait_for(WAIT_RECORDER)  # it lags: the recorder's queue must not overflow
                # counted from its last progress or the first tick it lacks (both <= now)
                self.wait_since = max(self.recorder_progress_at, self.recorder_behind_since)
                return
            req = self.runner.tick_due()
            if req is not None:
                self._publish_tick(req)
                step = self.runner.sim.step
                if self.feedforward_step == step:
                    self.tau = self.late_tick_torque(req)
                elif self.p.controlled and self.passive_step != step:
                    self._wait_for(WAIT_TORQUE)
                    return
                else:
                    self.tau = 0.0
            self._handle(self.runner.advance(self.tau))

    def realtime_tick(self) -> None:
        """Realtime: finish the current tick with its torque answer, or, when the answer is late
        (or was computed without the step's plan or strike), with the plan's torque
        (``late_tick_torque``); then start the next tick."""
        if self.waiting == DONE:
            return
        if self.req is not None:
            if self.p.controlled:
                t = self.latest_torque
                sim = self.runner.sim
                if t is None or t[0] != self.req.tick:  # no answer for this tick yet: late
                    self.late_ticks += 1
                    if self.req.tick - self.event_tick <= LATE_AFTER_EVENT_TICKS:
                        self.late_ticks_after_event += 1
                    self.late_ticks_step += 1
                    self.tau = self.late_tick_torque(self.req)
                elif t[1:3] != (sim.step, sim.phase is Phase.TO_STRIKE):
                    # answered without the step's plan or its strike (the command or the strike
                    # had not reached the controller): the plan's torque, as for a late tick
                    self.counters["stale torque answers"] += 1
                    self.tau = self.late_tick_torque(self.req)
                else:
                    self.tau = t[3]
            while self.runner.sim.time < self.runner.tick_end and self.waiting != DONE:
                self._handle(self.runner.advance(self.tau))
        if self.waiting == DONE:
            return
        req = self.runner.tick_due()
        if req is not None:
            self._publish_tick(req)

    def late_tick_torque(self, req: TickRequest) -> float:
        """The torque of a tick whose answer is late: the feed-forward of the swing plan the
        controller holds for this step (the tick average of the plan's computed torque, eq. 4
        solved for tau along phi_des, at the measured stance state: ``feedforward_torque``), or
        zero where the controller itself answers zero (no plan for this step yet, or its strike
        has happened; with the ``clearance`` swing the controller answers the approach after a
        strike, which a late tick there does not reproduce: it is passive, and the next answer
        corrects it).

        Why this and not the last answer: the answer of tick n is tau_ff,n + u_n (``tick_torque``);
        held into tick n+1 it is off the plan by tau_ff,n+1 - tau_ff,n + u_n, i.e. one tick of
        the plan's torque rate plus a correction meant for errors the tick before - and across
        an event it is a torque of another plan (the last answer before the strike, which may be
        the strike aim's, held on the new swing leg; the previous step's after mid-stance). The
        feed-forward is the plan's own torque at this tick: it makes phi'' = phi_des'' whenever
        phi is on the plan, so a late tick adds no error of its own (only the correction u_n is
        missing for a tick; the next answer restores it). Within two ticks of the strike (as the
        measured stance predicts it, ``time_to_strike``) the controller's answer is the strike
        aim, one torque meant to be held up to the strike: there the latest answer of this plan
        is held. Zero is what the lockstep fallback and the controller apply when there is no
        plan: the passive swing. Measured in process (test_lockstep.py), a push of 0.02 at step
        0, every 2nd / 3rd / 5th answer late: the largest |phi - phi_des| over the swing 1.1e-6
        against 1.5e-5 holding the latest answer; every answer late (a dead controller): strike
        2.7e-7 rad off the command against 3.1e-3 with zero held."""
        sim = self.runner.sim
        plan = self.rt_plan
        if plan is None or plan[0] != sim.step or sim.phase is not Phase.TO_STRIKE:
            return 0.0
        _, t_mid, swing = plan
        m = req.measured
        tau = feedforward_torque(swing, req.time - t_mid, self.runner.dt, m.theta, m.theta_dot,
                                 swing.slope_rad)  # fmt: skip
        last = self.latest_torque
        if last is not None and last[1:3] == (sim.step, True) and 0 < req.tick - last[0] <= 2:
            left = time_to_strike(m.theta, m.theta_dot, swing.phi_strike, swing.slope_rad)
            if left < 2.0 * self.runner.dt:  # the strike aim's torque, meant to be held to it
                tau = last[3]
        limit = self.p.max_hip_torque
        return min(max(tau, -limit), limit) if math.isfinite(tau) else 0.0

    def _publish_tick(self, req: TickRequest) -> None:
        self.req = req
        self.emit(TickOut(req, self.tau, self.runner.sim.slope_rad))
        self.asked_at = self.clock()
        if self.pace_recorder and self.recorded_tick >= req.tick - 1:
            self.recorder_behind_since = self.asked_at  # it had every earlier tick

    def _wait_for(self, what: str) -> None:
        self.waiting = what
        self.wait_since = self.clock()

    def _resume(self, what: str) -> None:
        if what in self.degraded:
            self.degraded.discard(what)
            status = None if self.degraded else ("info", "normal control")
            self.emit(Note("info", f"{what} answers are back: normal control resumed", status))
        self.waiting = None
        self._run()

    # -- what the simulator reports -----------------------------------------------------------
    def _handle(self, reports) -> None:
        for rep in reports:
            if isinstance(rep, MidStanceReport | StrikeReport):
                self.event_tick = self.runner.next_tick
            if isinstance(rep, MidStanceReport):
                self._settle_requests(rep.event.time)
                self._mid_stance(rep)
            elif isinstance(rep, ContactReport):
                self._contact(rep)
            elif isinstance(rep, StrikeReport):
                self.emit(rep)
            elif isinstance(rep, FallEvent):
                self._settle_requests(rep.time)
                self._fall(rep)

    def _settle_requests(self, time: float) -> None:
        """Report the requests whose step's impulse the simulator has just applied (it applies
        them at the mid-stance, before the event; a pull that throws the walker back is applied
        and then reported as a fall)."""
        pending = self.runner.sim.pending_step_impulses
        for step in sorted(s for s in self.requested if s not in pending):
            for rid, impulse in self.requested.pop(step):
                self.emit(DisturbanceOutcome(rid, APPLIED, impulse, True, step, time))

    def _mid_stance(self, rep: MidStanceReport) -> None:
        sim = self.runner.sim
        self.emit(
            MidStanceOut(
                rep,
                self.runner.next_tick,
                sim.last_step_hip_work,
                self.late_ticks_step,
                sim.last_step_hip_work_positive,
                sim.last_step_hip_work_negative,
            )
        )
        self.late_ticks_step = 0
        self.rt_mid = (rep.event.step, rep.event.time, rep.measured)
        self.last_mid_step = rep.event.step
        if rep.event.step >= self.p.steps:
            self._finish(EXIT_DONE, "done")
            return
        if self.p.controlled and not self.p.realtime:
            self.passive_step = self.feedforward_step = None  # try control again
            self.rt_plan = self.plan_inputs = None
            self._wait_for(WAIT_COMMAND)

    def _contact(self, rep: ContactReport) -> None:
        self.emit(rep)
        if self.p.realtime or self.passive_step == rep.event.step:
            # No waiting: the mid-stance command's push-off (0 on a passive step).
            self._handle(self.runner.resolve_contact(self.runner.sim.push_off))
            return
        self._wait_for(WAIT_PUSH_OFF)

    def _fall(self, ev: FallEvent) -> None:
        text = f"the walker fell at step {ev.step}, t = {ev.time:.4f}: {ev.reason.value}"
        self.emit(ev)
        self.emit(Note("error", text, ("error", text)))
        self.counters["falls"] += 1
        if self.p.on_fall == "reset" and ev.step + 1 < self.p.steps:
            self._reset_after_fall(ev.step + 1)
            return
        self._finish(EXIT_FELL, text)

    def _reset_after_fall(self, step: int) -> None:
        """Start again at mid-stance ``step`` in the gait of that step's slope, at the next tick
        boundary (sim time and tick numbers go on; disturbances scheduled at steps are kept)."""
        sim = self.runner.sim
        td, phi, phi_dot = mid_stance_swing_state(
            sim.terrain.slope_at_step(step), None, self.p.flat_slope_threshold_rad
        )
        if self.p.controlled and self.p.swing_planner == "clearance":
            phi, phi_dot = start_swing_state(td, self.p.pass_rate)
        sim.restart_at_mid_stance(step, self.runner.tick_end, td, phi, phi_dot)
        self.tau = 0.0
        self.emit(Note("warn", f"reset: walking again from mid-stance {step}"))
        self._handle(self.runner.start())

    def _finish(self, code: int, why: str) -> None:
        self.waiting = DONE
        t = self.runner.sim.time
        for step in sorted(self.requested):
            for rid, impulse in self.requested.pop(step):
                reason = f"the run ended ({why}) before mid-stance {step}"
                self.emit(DisturbanceOutcome(rid, DROPPED, impulse, True, step, t, reason))
        self.counters["late ticks"] = self.late_ticks
        self.counters["late ticks just after a mid-stance or strike"] = self.late_ticks_after_event
        self.counters["late step commands"] = self.late_commands
        if self.p.push_off_at_contact:
            self.counters["late push-off answers"] = self.late_push_offs
        self.emit(Finished(code, why))

    # -- inputs -------------------------------------------------------------------------------
    def torque_answer(self, tick: int, step: int, swing_active: bool, effort: float) -> None:
        """A hip torque for ``tick``, computed with the plan of ``step`` and knowing (or not)
        that its strike happened; raises ``Rejected`` for an unusable value."""
        if not math.isfinite(effort) or abs(effort) > self.p.max_hip_torque:
            raise Rejected(f"hip torque {effort} (m g l) outside +-{self.p.max_hip_torque}")
        self.latest_torque = (tick, step, swing_active, effort)
        if self.waiting != WAIT_TORQUE or self.req is None:
            return
        if tick != self.req.tick:
            self.counters["old torque answers"] += 1
            return
        sim = self.runner.sim
        if step != sim.step or swing_active != (sim.phase is Phase.TO_STRIKE):
            self.counters["stale torque answers"] += 1  # computed before an event arrived
            return
        self.tau = effort
        self.answered.add(WAIT_TORQUE)
        self._resume(WAIT_TORQUE)

    def step_command(
        self,
        step: int,
        push_off: float,
        plan_inputs: tuple[float, float, float] | None = None,
    ) -> None:
        """Step ``step``'s command (its push-off; the step angle is the swing controller's).
        Realtime: ``plan_inputs`` (the command's phi_strike, theta'_mid and slope estimate) give
        the swing plan the controller makes of it, for ticks whose answer is late."""
        sim = self.runner.sim
        if self.p.realtime:
            if step == sim.step and sim.phase is Phase.TO_STRIKE:
                sim.push_off = push_off
                if plan_inputs is not None:
                    self._make_plan(step, *plan_inputs)
            else:
                self.late_commands += 1
            return
        if self.waiting == WAIT_COMMAND and step == self.last_mid_step:
            sim.push_off = push_off
            if plan_inputs is not None:  # planned only if a torque times out (lockstep)
                self.plan_inputs = (step, *plan_inputs)
            self.answered.add(WAIT_COMMAND)
            self._resume(WAIT_COMMAND)
        else:
            self.counters["old step commands"] += 1

    def _make_plan(self, step: int, phi_strike: float, theta_dot_mid: float, slope: float) -> None:
        """The plan the swing controller makes of step ``step``'s command
        (``swing_controller_node``), from the state measured at its mid-stance."""
        mid = self.rt_mid
        self.rt_plan = None
        if mid is None or mid[0] != step:
            return
        try:
            plan = make_plan(self.p.swing_planner, step, mid[2].phi, mid[2].phi_dot, phi_strike,
                             theta_dot_mid, slope)  # fmt: skip
        except ValueError:  # the controller cannot plan it either: no plan
            return
        self.rt_plan = (step, mid[1], plan)

    def push_off_answer(self, step: int, push_off: float) -> None:
        """The push-off for the contact that ends step ``step``, chosen at the contact; raises
        ``Rejected`` for an unusable value."""
        if not math.isfinite(push_off) or not 0.0 <= push_off <= self.p.push_off_max:
            raise Rejected(f"push-off {push_off} outside [0, {self.p.push_off_max}]")
        if self.waiting != WAIT_PUSH_OFF or step != self.runner.sim.step:
            if self.p.realtime:
                self.late_push_offs += 1
            else:
                self.counters["old push-off answers"] += 1
            return
        self._resolve_contact(push_off, answered=True)

    def _resolve_contact(self, push_off: float, answered: bool) -> None:
        self.waiting = None
        self._handle(self.runner.resolve_contact(push_off))
        if self.waiting is not None:  # ended (or reset) by a fall
            return
        if answered:
            self._resume(WAIT_PUSH_OFF)
        else:
            self._run()

    def disturbance(self, impulse: float, at_step: bool, step: int, request_id: int = 0) -> None:
        """A horizontal hip impulse, now or at the mid-stance of ``step``. Its outcome is emitted
        (``DisturbanceOutcome``); a refused one also raises ``Rejected`` with the reason.

        ``max_impulse`` bounds the total |impulse| accepted for one step (the step of the
        mid-stance it is scheduled at, or the step in progress for one applied now): messages
        add up, so four pushes of 0.5 at one step are not 2.0. A step must be ahead of the last
        mid-stance, at most ``max_steps_ahead`` after it, and not after the run's last step."""
        sim = self.runner.sim
        where = step if at_step else sim.step
        reason = ""
        if not math.isfinite(impulse) or abs(impulse) > self.p.max_impulse:
            reason = f"impulse {impulse} is not within +-{self.p.max_impulse} (max_impulse)"
        elif self.waiting == DONE:
            reason = "the run has ended"
        elif at_step and step <= self.last_mid_step:
            reason = f"step {step} has already passed (last mid-stance {self.last_mid_step})"
        elif at_step and step > self.p.steps:
            reason = f"step {step} is after the run's last step ({self.p.steps})"
        elif at_step and step - max(self.last_mid_step, 0) > self.p.max_steps_ahead:
            reason = (
                f"step {step} is {step - max(self.last_mid_step, 0)} steps ahead of the last "
                f"mid-stance ({self.last_mid_step}); at most {self.p.max_steps_ahead} "
                "(max_steps_ahead)"
            )
        else:
            total = self.impulse_per_step.get(where, 0.0) + abs(impulse)
            if total > self.p.max_impulse * (1.0 + 1e-12):
                reason = (
                    f"impulse {impulse:+g} would make the total |impulse| at step {where} "
                    f"{total:g}, over {self.p.max_impulse} (max_impulse, a bound per step)"
                )
        if reason:
            self.emit(
                DisturbanceOutcome(request_id, REFUSED, impulse, at_step, where, sim.time, reason)
            )
            raise Rejected(reason)
        self.impulse_per_step[where] = self.impulse_per_step.get(where, 0.0) + abs(impulse)
        self.counters["disturbances applied"] += 1
        if at_step:
            sim.schedule_impulse_at_step(step, impulse)
            self.requested.setdefault(step, []).append((request_id, impulse))
            self.emit(DisturbanceOutcome(request_id, SCHEDULED, impulse, True, step, sim.time))
            self.emit(Note("info", f"impulse {impulse:+g} scheduled at step {step}"))
        else:
            self.emit(Note("info", f"impulse {impulse:+g} applied now (t = {sim.time:.4f})"))
            self.emit(DisturbanceOutcome(request_id, APPLIED, impulse, False, where, sim.time))
            fall = sim.apply_impulse_now(impulse)
            if fall is not None:
                self._fall(fall)

    def recorded(self, tick: int) -> None:
        """The recorder has written /clock up to ``tick`` (its first report means ready)."""
        self.recorder_ready = True
        if tick > self.recorded_tick:
            self.recorder_progress_at = self.clock()
            if self.waiting == WAIT_RECORDER:
                self.wait_since = self.recorder_progress_at  # the timeout counts from progress
        self.recorded_tick = max(self.recorded_tick, tick)
        if self.recorder_stalled_at is not None and self.recorded_tick > self.recorder_stalled_at:
            # it makes progress again (e.g. it was stopped and continued): pace on it as before,
            # so only the ticks of the stall can be lost (the bag has a gap record for them)
            self.recorder_stalled_at = None
            self.stall_base_tick = 0
            self.emit(
                Note(
                    "info",
                    f"the recorder makes progress again (tick {self.recorded_tick}): pacing on it",
                    None if self.degraded else ("info", "normal control"),
                )
            )
        if (
            self.waiting == WAIT_RECORDER
            and self.runner.next_tick - self.recorded_tick <= self.p.recorder_lag_ticks // 2
        ):
            self._resume(WAIT_RECORDER)

    def check_timeouts(self) -> None:
        """Called periodically (lockstep): re-ask an overdue torque, fall back to a passive step
        when a controller does not answer, stop pacing on a recorder that makes no progress."""
        what = self.waiting
        now = self.clock()
        if what == WAIT_RECORDER and self.recorder_stalled_at is not None:
            self.stall_base_tick = self.runner.next_tick  # still stalled: the next window
            self._resume(WAIT_RECORDER)
            return
        if what == WAIT_RECORDER and now - self.wait_since > max(
            self.p.recorder_timeout_s, self.p.command_timeout_s
        ):
            self.recorder_stalled_at = self.recorded_tick
            self.stall_base_tick = self.runner.next_tick
            self.counters["recorder stalls"] += 1
            self.emit(
                Note(
                    "warn",
                    f"the recorder reported no progress for {self.p.recorder_timeout_s:g} s: "
                    "walking on until it makes progress again (the bag may miss joint states; "
                    "the recorder writes a gap record for each stretch it did not receive)",
                    ("warn", "not pacing on the recorder (no progress)"),
                )
            )
            self._resume(WAIT_RECORDER)
            return
        if what == WAIT_PUSH_OFF:
            limit = self.p.command_timeout_s
            if limit <= 0.0 or now - self.wait_since < limit:
                return
            self.counters["push_off timeouts"] += 1
            fallback = self.runner.sim.push_off
            msg = (
                f"no push-off answer for the contact of step {self.runner.sim.step} within "
                f"{limit} s: fallback, the mid-stance command's push-off {fallback:g}"
            )
            self.degraded.add(what)
            self.emit(Note("warn", msg, ("warn", msg)))
            self._resolve_contact(fallback, answered=False)
            return
        if what not in (WAIT_TORQUE, WAIT_COMMAND):
            return
        if what == WAIT_TORQUE and self.req is not None and now - self.asked_at >= self.p.reask_s:
            # A controller that (re)started after the joint state went out never saw it: ask
            # again. Duplicates are harmless (same tick, same answer).
            self.emit(Resend(self.req.tick))
            self.asked_at = now
            self.counters["joint states re-sent"] += 1
        limit = self.p.command_timeout_s
        if what not in self.answered and limit > 0.0:
            limit = max(limit, self.p.first_answer_timeout_s)
        if limit <= 0.0 or now - self.wait_since < limit:
            return
        self.counters[f"{what} timeouts"] += 1
        step = self.runner.sim.step
        detail = (
            f"no hip torque for tick {self.req.tick if self.req else '?'}"
            if what == WAIT_TORQUE
            else f"no step command for step {self.last_mid_step}"
        )
        if what == WAIT_TORQUE and self.plan_inputs is not None and self.plan_inputs[0] == step:
            self._make_plan(*self.plan_inputs)
        if what == WAIT_TORQUE and self.rt_plan is not None and self.rt_plan[0] == step:
            rest = "goes on the feed-forward of its plan (the step command's push-off kept)"
            self.feedforward_step = step
            self.tau = self.late_tick_torque(self.req) if self.req is not None else 0.0
        else:
            rest = "goes on passive (zero hip torque, no push-off)"
            self.passive_step = step
            self.tau = 0.0
            self.runner.sim.push_off = 0.0
        msg = (
            f"{detail} within {limit} s: fallback, step {step} {rest}; control resumes when "
            "the controller answers"
        )
        self.degraded.add(what)
        self.emit(Note("warn", msg, ("warn", msg)))
        self.waiting = None
        self._run()
