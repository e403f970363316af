"""In-process closed loop: the simulator and the whole control stack without ROS.

The simulator runs the protocol of the ROS ``sim_node`` (``lockstep.SimProtocol``), and the
controllers answer it in the order of the ROS graph's messages, so a stack run and
``run_scenario`` give the same numbers:

1. the simulator reports mid-stance k (after any disturbance scheduled for it);
2. the gait supervisor sets the reference from the mid-stance, the latest slope estimate and the
   last strike angle;
3. the DCLF controller computes the step command (phi_k-, push-off);
4. the swing controller plans the swing and answers each control tick's joint state with a torque;
5. the simulator applies the torque over the tick; at the heel strike the slope estimator updates;
6. with the push-off chosen at contact (``reference: robust``), the simulator stops when the swing
   foot touches the ground: the slope estimator updates from that contact, the DCLF controller
   answers the push-off (``dclf.contact_push_off``) and the simulator applies the impact.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace

from walker_ros.core.control.dclf import (
    DclfParams,
    StepCommand,
    contact_push_off,
    dclf_step_command,
    lyapunov,
)
from walker_ros.core.control.gait_supervisor import GaitReference, GaitSupervisor, SupervisorParams
from walker_ros.core.control.slope_estimator import (
    SlopeEstimator,
    SlopeEstimatorParams,
    measurement_variance_for,
)
from walker_ros.core.control.stance_filter import FilterParams, StanceSwingFilter
from walker_ros.core.control.swing_constraint import ClearancePlan, start_swing_state
from walker_ros.core.control.swing_control import SwingController, SwingControlParams
from walker_ros.core.dynamics.energy import cost_of_transport, push_off_work
from walker_ros.core.dynamics.kinematics import (
    DIP_TOLERANCE,
    allowed_dip,
    is_trip,
    least_valley_dip,
)
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.core.gait.initial_state import mid_stance_swing_state
from walker_ros.core.gait.step_map import step_length
from walker_ros.core.sim.hybrid_sim import FallEvent, MidStanceEvent, WalkerSimulator
from walker_ros.core.sim.lockstep import (
    WAIT_COMMAND,
    WAIT_PUSH_OFF,
    WAIT_TORQUE,
    MidStanceOut,
    Output,
    ProtocolParams,
    SimProtocol,
    TickOut,
)
from walker_ros.core.sim.runner import ContactReport, SimRunner, StrikeReport
from walker_ros.core.sim.scenario import Scenario
from walker_ros.core.sim.sensors import (
    DEFAULT_FOOT_MASS_KG,
    VELOCITY_NOISE_FACTOR,
    SensorModel,
    SiJoints,
)


def control_tick(control_rate_hz: float, leg_length_m: float, gravity_m_s2: float) -> float:
    """Control period in dimensionless time: (1 / rate) sqrt(g / l)."""
    return math.sqrt(gravity_m_s2 / leg_length_m) / control_rate_hz


@dataclass(frozen=True)
class LoopConfig:
    control_rate_hz: float = 200.0
    leg_length_m: float = 1.0
    gravity_m_s2: float = 9.81
    foot_mass_kg: float = DEFAULT_FOOT_MASS_KG  # m: the hip torque's unit m g l in N m
    sensor_noise_std_rad: float = 0.0
    seed: int = 0
    foot_mass_ratio: float = 0.01
    converge_tolerance: float = 0.005
    dclf: DclfParams = field(default_factory=DclfParams)
    swing: SwingControlParams = field(default_factory=SwingControlParams)
    supervisor: SupervisorParams = field(default_factory=SupervisorParams)
    estimator: SlopeEstimatorParams = field(default_factory=SlopeEstimatorParams)

    @property
    def tick(self) -> float:
        """Control period in dimensionless time: (1 / rate) sqrt(g / l)."""
        return control_tick(self.control_rate_hz, self.leg_length_m, self.gravity_m_s2)


@dataclass
class StepRecord:
    """One row of steps.csv: mid-stance k and the step that follows it."""

    step: int
    time: float
    slope_true: float
    slope_est: float
    theta_dot_mid: float
    theta_dot_ref: float
    v_k: float
    v_next_predicted: float = math.nan
    phi_command: float = math.nan
    phi_strike: float = math.nan
    push_off: float = 0.0
    push_off_planned: float = 0.0  # the mid-stance command's (push_off: the one applied)
    hip_work: float = 0.0
    push_off_work: float = 0.0
    step_length: float = math.nan
    min_foot_clearance: float = math.nan
    max_foot_dip: float = 0.0
    min_foot_height: float = math.nan  # least swing-foot height, previous strike to this strike
    vertex_rad: float = 0.0  # terrain corner at the stance foot (its slope minus the last one's)
    unavoidable_dip: float = 0.0  # kinematics.least_valley_dip of that corner (geometric floor)
    allowed_dip: float = 0.0  # kinematics.allowed_dip: deeper (+ DIP_TOLERANCE) is a trip
    trip: bool = False  # kinematics.is_trip
    strike_time: float = math.nan
    saturated: bool = False
    mode: str = ""
    regime: str = ""
    impulse: float = 0.0  # hip impulse applied at mid-stance k or during the step after it
    fell: bool = False
    fall_reason: str = ""
    impulse_time: float = math.nan  # when the (last) impulse of this row was applied
    dclf_lambda: float = math.nan  # the DCLF rate lambda step k's command was computed with
    late_ticks: int = (
        0  # realtime stack: ticks of step k whose torque answer was late (0 in process)
    )
    # hip work of the step split by sign (energy.py): ``hip_work`` above is the absolute work
    # |W| = W+ - W- (the name older files and readers know), ``hip_work_abs`` the same by name
    hip_work_positive: float = 0.0
    hip_work_negative: float = 0.0  # <= 0
    hip_work_abs: float = 0.0


CSV_COLUMNS = list(StepRecord.__dataclass_fields__)


@dataclass
class RunResult:
    scenario: Scenario
    rows: list[StepRecord]
    fell: bool
    fall_reason: str
    summary: dict


def initial_simulator(
    scn: Scenario, cfg: LoopConfig, start: tuple[float, float, float] | None = None
) -> WalkerSimulator:
    """The walker at mid-stance 0 of ``scn`` (its gait, or its initial velocity; or ``start`` =
    (theta', phi, phi') at mid-stance 0 if given), with the scenario's disturbances scheduled.
    A controlled walker with the ``clearance`` swing starts with its legs passing on the swing
    constraint (``swing_constraint.start_swing_state``; the stance is that of the gait)."""
    slope0 = scn.terrain.slope_at_step(0)
    if start is not None:
        theta_dot_0, phi_0, phi_dot_0 = start
    else:
        theta_dot_0, phi_0, phi_dot_0 = mid_stance_swing_state(
            slope0, scn.theta_dot_mid_0, cfg.supervisor.flat_slope_threshold_rad
        )
        if scn.control != "passive" and scn.swing_planner == "clearance":
            phi_0, phi_dot_0 = start_swing_state(theta_dot_0, cfg.swing.pass_rate)
    sim = WalkerSimulator.at_mid_stance(theta_dot_0, phi_0, phi_dot_0, scn.terrain)
    for d in scn.disturbances:
        sim.schedule_impulse_at_step(d.step, d.impulse)
    return sim


def supervisor_params_for(scn: Scenario, cfg: LoopConfig) -> SupervisorParams:
    tdr = scn.theta_dot_ref if scn.theta_dot_ref is not None else math.nan
    return replace(cfg.supervisor, reference_mode=scn.reference, theta_dot_ref_fixed=tdr)


def run_scenario(
    scn: Scenario,
    cfg: LoopConfig | None = None,
    progress: Callable[[int, int], None] | None = None,
    on_tick: Callable[[int, float, WalkerState, float], None] | None = None,
    start: tuple[float, float, float] | None = None,
    on_mid_stance: Callable[[MidStanceEvent], None] | None = None,
) -> RunResult:
    """Walk ``scn`` in process; one ``StepRecord`` per mid-stance (0 .. steps).

    The simulator runs the same protocol as the ROS ``sim_node`` (``lockstep.SimProtocol``); the
    controllers answer it directly, in the order the graph's messages would reach them.
    ``on_tick(tick, time, state, tau)`` sees the exact state at each tick start and its torque;
    ``on_mid_stance(event)`` each mid-stance event (the full state); ``start`` = (theta', phi,
    phi') at mid-stance 0 replaces the scenario's start (for step-to-step maps)."""
    cfg = cfg or LoopConfig()
    if scn.sensor_noise_std_rad is not None:  # the scenario's noise, if it names one
        cfg = replace(cfg, sensor_noise_std_rad=scn.sensor_noise_std_rad)
    if scn.sensor_noise_seed is not None:
        cfg = replace(cfg, seed=scn.sensor_noise_seed)
    dclf_params = replace(cfg.dclf, lambda_=scn.lambda_)
    sim = initial_simulator(scn, cfg, start)
    sensors = SensorModel(cfg.sensor_noise_std_rad, cfg.seed)
    est_params = replace(cfg.estimator, initial_slope_rad=scn.terrain.slope_at_step(0))
    if cfg.sensor_noise_std_rad > 0:
        est_params = replace(
            est_params, measurement_variance=measurement_variance_for(cfg.sensor_noise_std_rad)
        )
    estimator = SlopeEstimator(est_params)
    # with sensor noise: the controllers read the Kalman filter of the walker's state over every
    # tick (stance_filter.py); without noise the samples themselves
    noisy = cfg.sensor_noise_std_rad > 0.0
    state_filter = StanceSwingFilter(FilterParams(cfg.sensor_noise_std_rad)) if noisy else None
    rate_variance = (VELOCITY_NOISE_FACTOR * cfg.sensor_noise_std_rad) ** 2
    supervisor = GaitSupervisor(supervisor_params_for(scn, cfg))
    swing = SwingController(replace(cfg.swing, planner=scn.swing_planner))
    filtered_swing = FilteredSwing(swing, state_filter) if state_filter is not None else None
    controlled = scn.control != "passive"
    # the joint state reaches the stack's swing controller in SI units and is read back, its
    # torque reaches the stack's simulator in N m and is converted back (the same rounding here)
    joints = SiJoints.of_robot(cfg.leg_length_m, cfg.gravity_m_s2, cfg.foot_mass_kg)
    outputs: list[Output] = []
    protocol = SimProtocol(
        SimRunner(sim, sensors, cfg.tick),
        ProtocolParams(
            steps=scn.steps,
            controlled=controlled,
            flat_slope_threshold_rad=cfg.supervisor.flat_slope_threshold_rad,
            push_off_at_contact=scn.push_off_at_contact,
            push_off_max=dclf_params.push_off_max,
            swing_planner=scn.swing_planner,
            pass_rate=cfg.swing.pass_rate,
        ),
        outputs.append,
    )

    rows: list[StepRecord] = []
    last_phi: float | None = None
    fell, fall_reason = False, ""
    command: StepCommand | None = None  # the answer to the protocol's wait for a command
    step_command: StepCommand | None = None  # the command of the step now walked
    push_off: tuple[int, float] | None = None  # the answer to the wait for a push-off
    torque: tuple[int, int, bool, float] | None = None  # ... and to its wait for a torque
    mid_plan: tuple | None = None  # (noisy runs) the arguments of this step's swing plan
    protocol.start()
    while True:
        for out in outputs:
            if isinstance(out, TickOut):
                req = out.request
                measured = joints.as_read(req.measured)
                if state_filter is not None and state_filter.ready:
                    measured = state_filter.tick(req.time, measured)
                    if state_filter.push_seen is not None and mid_plan is not None:
                        # a push at mid-stance too small for its one rate sample, seen now in
                        # the angles: the swing planned again from the mid-stance state it gave
                        # (the constraint the noise-free walker plans from the pushed state)
                        replan_swing(swing, mid_plan, state_filter.push_seen)
                if filtered_swing is None or not controlled:
                    tau = swing.torque(req.time, cfg.tick, measured) if controlled else 0.0
                else:
                    tau = filtered_swing.torque(req.time, cfg.tick, measured)
                tau = joints.as_applied(tau)  # what the sim applies of the SI torque sent
                if state_filter is not None:
                    state_filter.hold(tau)
                plan_step = swing.plan.step if swing.plan is not None else -1
                torque = (req.tick, plan_step, swing.active, tau)
                if on_tick is not None:
                    on_tick(req.tick, req.time, req.state, tau)
            elif isinstance(out, MidStanceOut):
                ev, meas = out.report.event, out.report.measured
                if state_filter is not None:
                    if not state_filter.ready:
                        est0 = estimator.estimate
                        state_filter.start(ev.time, meas, est0.slope_rad, est0.variance)
                    else:
                        td_mid = state_filter.mid_stance(ev.time, meas)
                        stance_slope = state_filter.slope_measurement()
                        if stance_slope is not None and estimator.estimate.step >= 0:
                            estimator.update_from_stance(ev.step, *stance_slope)
                        meas = state_filter.state()._replace(theta_dot=td_mid)
                if on_mid_stance is not None:
                    on_mid_stance(ev)
                if rows:
                    rows[-1].hip_work = rows[-1].hip_work_abs = out.hip_work_last_step
                    rows[-1].hip_work_positive = out.hip_work_positive_last_step
                    rows[-1].hip_work_negative = out.hip_work_negative_last_step
                ref: GaitReference = supervisor.update(
                    ev.step, meas.theta_dot, estimator.estimate.slope_rad, last_phi
                )
                row = StepRecord(
                    step=ev.step,
                    time=ev.time,
                    slope_true=ev.slope_rad,
                    slope_est=estimator.estimate.slope_rad,
                    theta_dot_mid=ev.state.theta_dot,
                    theta_dot_ref=ref.theta_dot_ref,
                    v_k=lyapunov(ev.state.theta_dot, ref.theta_dot_ref),
                    mode=ref.mode.value,
                    regime=ref.regime,
                    impulse=ev.impulse_applied,
                    impulse_time=ev.time if ev.impulse_applied else math.nan,
                )
                rows.append(row)
                if progress is not None:
                    progress(ev.step, scn.steps)
                if controlled and ev.step < scn.steps:
                    command = dclf_step_command(
                        ev.step,
                        meas.theta_dot,
                        ref.theta_dot_ref,
                        estimator.estimate.slope_rad,
                        ref.phi_ref,
                        dclf_params,
                        ref.regime if scn.reference == "robust" else None,
                    )
                    step_command = command
                    row.phi_command = command.phi_strike
                    row.v_next_predicted = command.v_next_predicted
                    row.saturated = command.saturated
                    row.push_off_planned = command.push_off
                    row.dclf_lambda = dclf_params.lambda_
                    swing.plan_step(
                        command.step,
                        command.phi_strike,
                        command.theta_dot_mid,
                        command.slope_est_rad,
                        ev.time,
                        meas.phi,
                        meas.phi_dot,
                    )
                    if state_filter is not None and isinstance(swing.plan, ClearancePlan):
                        mid_plan = (
                            command.step,
                            command.phi_strike,
                            command.theta_dot_mid,
                            command.slope_est_rad,
                            ev.time,
                            meas.phi,
                            meas.phi_dot,
                        )
            elif isinstance(out, ContactReport):
                contact = out.event
                theta_dot_before = out.theta_dot_measured
                if state_filter is not None and state_filter.ready:
                    # the filter's prediction and the contact's rate sample, variance-weighted
                    pred = state_filter.at(contact.time).theta_dot
                    p_var = state_filter.theta_dot_variance
                    w = p_var / (p_var + rate_variance)
                    theta_dot_before = pred + w * (theta_dot_before - pred)
                est = estimator.update(
                    contact.step, out.phi_measured, out.stance_angle_to_gravity_measured
                )
                if step_command is not None and step_command.step == contact.step:
                    answer = contact_push_off(
                        step_command,
                        theta_dot_before,
                        out.phi_measured,
                        out.stance_angle_to_gravity_measured,
                        est.slope_rad,
                        dclf_params,
                    )
                    push_off = (contact.step, answer.push_off)
            elif isinstance(out, StrikeReport):
                strike = out.event
                swing.on_strike(strike.time)
                mid_plan = None
                if estimator.estimate.step != strike.step:  # not measured at its contact
                    estimator.update(
                        strike.step, out.phi_measured, out.stance_angle_to_gravity_measured
                    )
                if state_filter is not None and state_filter.ready:
                    # through the impact with the push-off the controllers chose, onto the slope
                    # the estimator now has
                    new = estimator.estimate
                    state_filter.strike(strike.time, strike.push_off, new.slope_rad, new.variance)
                last_phi = out.phi_measured
                row = rows[-1]
                row.phi_strike = strike.before.phi
                row.push_off = strike.push_off
                row.push_off_work = push_off_work(strike.push_off)
                row.step_length = step_length(strike.before.phi)
                row.min_foot_clearance = strike.min_foot_clearance
                row.max_foot_dip = strike.max_foot_dip
                row.min_foot_height = strike.min_foot_height
                row.vertex_rad = strike.vertex_rad
                row.unavoidable_dip = least_valley_dip(strike.vertex_rad)
                row.allowed_dip = allowed_dip(strike.vertex_rad)
                row.trip = is_trip(strike.min_foot_height, strike.vertex_rad)
                row.strike_time = strike.time
            elif isinstance(out, FallEvent):
                fell, fall_reason = True, out.reason.value
                if rows:
                    rows[-1].fell = True
                    rows[-1].fall_reason = out.reason.value
        outputs.clear()
        waiting = protocol.waiting
        if waiting == WAIT_COMMAND and command is not None:
            protocol.step_command(
                command.step,
                command.push_off,
                (command.phi_strike, command.theta_dot_mid, command.slope_est_rad),
            )
            command = None
        elif waiting == WAIT_TORQUE and torque is not None:
            protocol.torque_answer(*torque)
            torque = None
        elif waiting == WAIT_PUSH_OFF and push_off is not None:
            protocol.push_off_answer(*push_off)
            push_off = None
        else:
            break
        if protocol.waiting == waiting and not outputs:  # the answer did not unblock it
            raise RuntimeError(f"the in-process controllers' answer was not taken ({waiting})")

    return RunResult(scn, rows, fell, fall_reason, summarize(scn, rows, fell, fall_reason, cfg))


APPROACH_DELAY = 0.25  # (noisy runs) time after a strike before the approach is planned


class FilteredSwing:
    """The swing torque from the filter's state (noisy runs). After a strike the swing stays
    passive for ``APPROACH_DELAY`` (the first 16 ticks at 200 Hz: the foot rises from the ground
    by itself, phi' - 2 theta' = -2 theta' > 0) so that the corner under the new stance foot,
    which the approach plan passes through (``swing_constraint.plan_approach_at_corner``; at a
    valley the pass is at its bisector, half the corner after mid-stance), is the filter's slope
    change from those ticks' angles (std ~ sigma / 4) rather than one state's (sigma). (Planning
    after 0.15 left 6 of 10 seeds of 1e-3 rad tripping at valleys within 150 steps; planning the
    approach again as that corner improved made it worse: trips within 20 steps.)"""

    def __init__(self, swing: SwingController, state_filter: StanceSwingFilter) -> None:
        self.swing, self.filter = swing, state_filter

    def torque(self, t: float, dt: float, est: WalkerState) -> float:
        swing = self.swing
        if not swing.active and swing.approach_due and swing.approach is None:
            since = math.inf if swing.strike_time is None else t - swing.strike_time
            if since < APPROACH_DELAY:
                return 0.0
            vertex, slope = self.filter.corner()
            if math.isfinite(vertex):
                return swing.torque(t, dt, est, (vertex, slope))
        return swing.torque(t, dt, est)


def replan_swing(swing: SwingController, mid_plan: tuple, d_theta_dot: float) -> None:
    """Plan the step's swing again (``swing.plan_step``) from its mid-stance state with theta'
    changed by ``d_theta_dot`` (a push there; phi' changes by (1 - cos(phi)) of it,
    ``impact.hip_impulse``), if the swing of that step is still on its plan."""
    step, phi_strike, td_mid, slope, t_mid, phi, phi_dot = mid_plan
    if not (swing.active and swing.plan is not None and swing.plan.step == step):
        return
    td_new = td_mid + d_theta_dot
    if not td_new < 0.0:
        return
    phi_dot_new = phi_dot + (1.0 - math.cos(phi)) * d_theta_dot
    swing.plan_step(step, phi_strike, td_new, slope, t_mid, phi, phi_dot_new)


def steps_to_converge_measured(rows: list[StepRecord], tol: float) -> int | None:
    """First step after which |theta'_k - ref| stays below ``tol`` (None if never): an absolute
    step index (``convergence`` counts it from the last disturbance)."""
    last_bad = None
    for r in rows:
        if not abs(r.theta_dot_mid - r.theta_dot_ref) < tol:  # nan counts as not converged
            last_bad = r.step
    if last_bad is None:
        return rows[0].step if rows else 0
    if last_bad == rows[-1].step:
        return None
    return last_bad + 1


def disturbances_walked(rows: list[StepRecord]) -> list[tuple[int, str]]:
    """(mid-stance, kind) of every disturbance a run met: a hip impulse at or after mid-stance k
    ("push" > 0, "pull" < 0) and the first mid-stance on a new slope ("slope change"), from the
    rows themselves (so scheduled pushes, pushes sent to a running stack and terrain all count)."""
    out: list[tuple[int, str]] = []
    prev: StepRecord | None = None
    for r in rows:
        if r.impulse != 0.0:
            out.append((r.step, "push" if r.impulse > 0.0 else "pull"))
        elif prev is not None and r.slope_true != prev.slope_true:
            if not (math.isnan(r.slope_true) or math.isnan(prev.slope_true)):
                out.append((r.step, "slope change"))
        prev = r
    return out


def convergence(rows: list[StepRecord], tol: float) -> dict:
    """Steps to converge counted from the last disturbance (``disturbances_walked``) or, with
    none, from the start: ``steps_to_converge`` = (first step after which |error| < ``tol``
    stays) - (the disturbance's step), None if the error never stays below ``tol``; with the
    step and kind counted from, the steps walked since, and the result as a sentence."""
    events = disturbances_walked(rows)
    start, kind = events[-1] if events else (rows[0].step if rows else 0, "start")
    after = [r for r in rows if r.step >= start]
    first_ok = steps_to_converge_measured(after, tol) if after else None
    conv = None if first_ok is None else first_ok - start
    observed = (after[-1].step - start) if after else 0
    what = f"the start (step {start})" if kind == "start" else f"the {kind} at step {start}"
    if conv is None:
        text = f"did not converge to |error| < {tol:g} within {observed} steps of {what}"
    else:
        text = f"converged to |error| < {tol:g} {conv} steps after {what}"
    return {
        "steps_to_converge": conv,
        "converged_from_step": start,
        "converged_from": kind,
        "steps_observed_after": observed,
        "convergence": text,
    }


def robot_of(cfg: LoopConfig) -> dict:
    """The robot a run's physical numbers are for (the same values as the stack's parameters
    foot_mass_kg, leg_length_m and gravity_m_s2): the hip torque's unit is m g l."""
    return {
        "foot_mass_kg": cfg.foot_mass_kg,
        "leg_length_m": cfg.leg_length_m,
        "gravity_m_s2": cfg.gravity_m_s2,
    }


def summarize(
    scn: Scenario, rows: list[StepRecord], fell: bool, fall_reason: str, cfg: LoopConfig
) -> dict:
    done = [r for r in rows if not math.isnan(r.step_length)]
    distance = sum(r.step_length for r in done)
    w_push = sum(r.push_off_work for r in done)
    w_hip = sum(r.hip_work for r in done)
    w_hip_pos = sum(r.hip_work_positive for r in done)
    w_hip_neg = sum(r.hip_work_negative for r in done)
    ratio = cfg.foot_mass_ratio
    conv = convergence(rows, cfg.converge_tolerance)
    return {
        "scenario": scn.name,
        "control": scn.control,
        "lambda": scn.lambda_,
        "steps_walked": len(done),
        "fell": fell,
        "fall_reason": fall_reason,
        "steps_to_converge": conv["steps_to_converge"],
        "converge_tolerance": cfg.converge_tolerance,
        "converged_from_step": conv["converged_from_step"],
        "converged_from": conv["converged_from"],
        "steps_observed_after": conv["steps_observed_after"],
        "convergence": conv["convergence"],
        "distance": distance,
        # actuator work (energy.py): push-off P^2/2 is never negative; the hip's by sign
        "push_off_work": w_push,
        "push_off_work_positive": w_push,
        "push_off_work_negative": 0.0,
        "push_off_work_abs": w_push,
        "hip_work": w_hip,  # absolute (the older name)
        "hip_work_abs": w_hip,
        "hip_work_positive": w_hip_pos,
        "hip_work_negative": w_hip_neg,
        "foot_mass_ratio": ratio,
        **robot_of(cfg),
        # positive mechanical work per weight and distance (the literature's CoT) ...
        "cost_of_transport": cost_of_transport(w_push, w_hip_pos, distance, ratio),
        "cot_positive": cost_of_transport(w_push, w_hip_pos, distance, ratio),
        # ... and the same with the absolute work
        "cot_abs": cost_of_transport(w_push, w_hip, distance, ratio),
        "saturated_steps": sum(1 for r in done if r.saturated),
        "min_foot_clearance": min(
            (r.min_foot_clearance for r in done if not math.isnan(r.min_foot_clearance)),
            default=math.nan,
        ),
        "steps_with_foot_dip": sum(1 for r in done if r.max_foot_dip > 0.0),
        "max_foot_dip": max((r.max_foot_dip for r in done), default=0.0),
        "min_foot_height": min(
            (r.min_foot_height for r in done if not math.isnan(r.min_foot_height)),
            default=math.nan,
        ),
        "steps_below_ground": sum(1 for r in done if r.min_foot_height < -DIP_TOLERANCE),
        "trips": sum(1 for r in done if r.trip),
        "max_avoidable_dip": max(
            (-r.min_foot_height - r.allowed_dip for r in done if not math.isnan(r.min_foot_height)),
            default=math.nan,
        ),
        "swing_planner": scn.swing_planner,
        "control_rate_hz": cfg.control_rate_hz,
        "sensor_noise_std_rad": cfg.sensor_noise_std_rad,
        "sensor_noise_seed": cfg.seed,
    }


def record_dict(r: StepRecord) -> dict:
    return asdict(r)
