"""Hip torque that tracks the swing plan, one control tick at a time (sec. 3.3).

The law is computed torque from eq. 4 (tau = model terms - desired phi'') plus PD feedback, held
for one tick. Because the torque is held constant over a tick, continuous-time computed torque
tracks the cubic only to O(dt^2). With ``exact_discretisation`` the torque of each tick is instead
refined with the model (Newton on tau, integrating eq. 4 over the tick with the same integrator as
the simulator) so that phi lands on the plan at the end of the tick, and in the tick that contains
the heel strike so that the strike happens at the commanded angle phi_k-. With a perfect model and
slope estimate the step then goes exactly where the DCLF law put it; with model error or sensor
noise the refinement is only as good as the model, and the PD terms are what is left.
"""

from __future__ import annotations

from dataclasses import dataclass

from walker_ros.core.dclf import StepCommand
from walker_ros.core.events import swing_foot_contact
from walker_ros.core.hybrid_sim import MidStanceEvent
from walker_ros.core.integrator import DEFAULT_MAX_SUBSTEP, Event, integrate
from walker_ros.core.model import WalkerState, phi_ddot_passive_terms
from walker_ros.core.swing_planner import SwingPlan, plan_swing


@dataclass(frozen=True)
class SwingControlParams:
    kp: float = 400.0
    kd: float = 40.0
    torque_limit: float = 50.0
    exact_discretisation: bool = True
    max_substep: float = DEFAULT_MAX_SUBSTEP

    def __post_init__(self) -> None:
        if self.kp < 0 or self.kd < 0:
            raise ValueError("kp and kd must be >= 0")
        if not self.torque_limit > 0:
            raise ValueError("torque_limit must be > 0")


_STRIKE_EVENTS = (Event("strike", swing_foot_contact, +1),)


def computed_torque(
    plan: SwingPlan, t: float, state: WalkerState, slope_rad: float, p: SwingControlParams
) -> float:
    """Continuous-time computed torque plus PD feedback at time ``t`` after mid-stance."""
    phi_des, phi_dot_des, phi_ddot_des = plan.reference(t)
    terms = phi_ddot_passive_terms(state.theta, state.theta_dot, state.phi, slope_rad)
    # phi'' = terms - tau; ask for phi'' = phi''_des + kp e + kd e'.
    return (
        terms - phi_ddot_des - p.kp * (phi_des - state.phi) - p.kd * (phi_dot_des - state.phi_dot)
    )


def _predict(state: WalkerState, dt: float, slope: float, tau: float, p: SwingControlParams):
    return integrate(state, dt, slope, tau, _STRIKE_EVENTS, p.max_substep)


def tick_torque(
    plan: SwingPlan,
    t: float,
    dt: float,
    state: WalkerState,
    slope_rad: float,
    p: SwingControlParams,
) -> float:
    """Hip torque for the tick [t, t + dt] after mid-stance, given the measured state at t."""
    tau = computed_torque(plan, t, state, slope_rad, p)
    if p.exact_discretisation:
        tau = _refine(plan, t, dt, state, slope_rad, tau, p)
    return max(-p.torque_limit, min(p.torque_limit, tau))


def _secant(fn, tau0: float, scale: float, limit: float) -> float | None:
    """Secant iterations on a scalar miss function; ``fn`` returns None where it is undefined."""
    m0 = fn(tau0)
    if m0 is None:
        return None
    if abs(m0) < 1e-14:
        return tau0
    tau1 = tau0 + m0 / scale
    for _ in range(20):
        m1 = fn(tau1)
        if m1 is None:  # stepped out of the region where the target exists: back off
            tau1 = 0.5 * (tau0 + tau1)
            continue
        if abs(m1) < 1e-14:
            return tau1
        if m1 == m0 or abs(tau1) > limit:
            return None
        tau0, tau1, m0 = tau1, tau1 - m1 * (tau1 - tau0) / (m1 - m0), m1
    return tau1 if abs(m0) < 1e-9 else None


def _refine(
    plan: SwingPlan,
    t: float,
    dt: float,
    state: WalkerState,
    slope: float,
    tau0: float,
    p: SwingControlParams,
) -> float:
    """Exact discretisation: land phi on the plan at the tick end, or, when the strike is due
    within this tick or the next, hold one torque over both ticks so that the strike happens at
    the commanded angle (the next tick then needs only a small correction)."""
    phi_end_des = plan.reference(t + dt)[0]
    limit = 10.0 * p.torque_limit

    def strike_miss(tau: float) -> float | None:
        res = _predict(state, 2.0 * dt, slope, tau, p)
        return res.state.phi - plan.phi_strike if res.event == "strike" else None

    def end_miss(tau: float) -> float | None:
        res = _predict(state, dt, slope, tau, p)
        return None if res.event == "strike" else res.state.phi - phi_end_des

    first = _predict(state, dt, slope, tau0, p)
    if first.event != "strike":
        tau = _secant(end_miss, tau0, 0.5 * dt * dt, limit)
        if tau is not None:
            nxt = _predict(state, 2.0 * dt, slope, tau, p)
            if nxt.event != "strike":
                return tau
            tau0 = tau
    # The strike is due within two ticks: aim the strike itself (phi moves ~ -t^2/2 per torque).
    tau = _secant(strike_miss, tau0, 2.0 * dt * dt, limit)
    return tau if tau is not None else tau0


class SwingController:
    """The swing controller node's core: one plan per step command, one torque per tick."""

    def __init__(self, params: SwingControlParams) -> None:
        self.params = params
        self.plan: SwingPlan | None = None
        self.t_mid = 0.0
        self.active = False

    def on_step_command(
        self, cmd: StepCommand, mid: MidStanceEvent, measured_phi: float, measured_phi_dot: float
    ) -> SwingPlan:
        return self.plan_step(
            cmd.step,
            cmd.phi_strike,
            cmd.theta_dot_mid,
            cmd.slope_est_rad,
            mid.time,
            measured_phi,
            measured_phi_dot,
        )

    def plan_step(
        self,
        step: int,
        phi_strike: float,
        theta_dot_mid: float,
        slope_est_rad: float,
        t_mid: float,
        measured_phi: float,
        measured_phi_dot: float,
    ) -> SwingPlan:
        """Plan the swing of ``step`` from its mid-stance (time ``t_mid``) to the strike."""
        self.plan = plan_swing(
            step, measured_phi, measured_phi_dot, phi_strike, theta_dot_mid, slope_est_rad
        )
        self.t_mid = t_mid
        self.active = True
        return self.plan

    def on_strike(self) -> None:
        self.active = False

    def torque(self, t: float, dt: float, measured: WalkerState) -> float:
        if not self.active or self.plan is None:
            return 0.0
        return tick_torque(
            self.plan, t - self.t_mid, dt, measured, self.plan.slope_rad, self.params
        )
