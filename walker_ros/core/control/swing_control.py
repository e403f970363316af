"""Hip torque that tracks the swing plan, one held torque per control tick (sec. 3.3).

Two plans implement one interface (``SwingReference``: phi_des, phi_des', phi_des'' at a time
after mid-stance and a stance state), chosen by ``SwingControlParams.planner``:

- ``clearance`` (the default walker): the virtual constraint phi_des(theta) of
  ``swing_constraint``, which keeps the swing foot above the ground from strike to strike; it is
  tracked from the first tick after each strike (the *approach*, to mid-stance) and then from
  mid-stance to the strike; phi_des' and phi_des'' follow from the stance state by the chain rule;
- ``cubic`` (the paper's, kept for its scenarios and figures): the cubic phi_des(t) of
  ``swing_planner`` from mid-stance to the commanded strike angle phi_k-, zero torque (the
  passive swing) from the strike to mid-stance.

The continuous computed torque of a plan follows from the phi'' equation of eq. 4,

    tau_ct(t) = sin(phi_des) (theta'^2 - cos(theta - gamma)) + sin(theta - gamma) - phi_des''(t),

which a held torque cannot follow exactly. The torque of the tick [t_n, t_n + dt] is

    tau_n = tau_ff,n + u_n    (clamped to +-torque_limit),

1. **feed-forward** ``tau_ff,n``: the tick average of tau_ct over [t_n, t_n + dt] (Simpson's rule,
   with the stance motion theta(t) predicted from the measured state by RK4 of theta'' =
   sin(theta - gamma), which the swing leg does not disturb). A held torque equal to the average
   gives the plan's phi' at the tick end to O(dt^3) and leaves a phi error of -tau_ct' dt^3 / 12;
2. **correction** ``u_n``: the errors e = phi - phi_des, e' = phi' - phi_des' at t_n are removed
   over a horizon of L time units by the held corrections u_j of least weighted energy
   sum_j h_j u_j^2 (``horizon_correction``). Near the strike the horizon shrinks to the predicted
   time left to it and the target becomes the strike state (phi_k-, 0); farther out it is the
   plan's state L ahead (a receding horizon). Being a minimum-energy transfer (its continuous
   limit is the cubic re-plan with gains 6 / L^2 and 4 / L: damping 0.82, no tick-to-tick
   alternation), the correction is spread over ``correction_horizon`` (~13 ticks at 200 Hz) and
   changes little from one tick to the next. Before and in a valley's band (``PassPlan``: the
   stance angles over which the foot passes the corner, one or two ticks long) the horizon is
   the time left to the band's end, at least ``BAND_MIN_TICKS`` ticks: a push at mid-stance
   changes theta' and not phi', and an error spread over 13 ticks would still be there when the
   foot crosses the corner (the trips of random terrain with pushes were such steps);
3. **strike aim** (``aim_strike``): once the strike is due within two ticks, one torque held up to
   it is found with the model (secant iterations on the exact-discretised eq. 4, the simulator's
   own integrator, compiled) so that the strike happens at the commanded angle phi_k- to 1e-12.
   Because the correction has already brought the swing onto the plan, this torque differs from
   the smooth one by little.

Why not pin phi to the plan at every tick end (the previous refinement): one held torque can match
one quantity, so pinning phi leaves phi' free and its error flips sign every tick
(e'_{n+1} = -e'_n - 2 e_n / dt), and the torque rang from tick to tick around the plan
(+25, -17, +30, -18, ... on ``paper_3_uneven``), inflating the hip work 3.6-fold.

Where the plan's errors come from: the rest of the tick in which mid-stance falls runs with the
torque held before the plan existed (zero), so the swing starts off its plan by
e' = tau_ct(0) delta (delta < dt), and the held torque leaves O(dt^3) per tick. With a wrong slope
estimate (the step after a slope change) the stance is not the planned one: the time to the strike
is then predicted from the measured stance state (eq. 17's integral from the current stance angle)
rather than taken from the plan, so the strike is aimed at when it really comes.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Protocol

from walker_ros.core.control.swing_constraint import (
    PassPlan,
    plan_approach_at_corner,
    plan_to_strike,
    plan_to_strike_after_pass,
    strike_vertex,
)
from walker_ros.core.control.swing_params import SwingControlParams
from walker_ros.core.control.swing_planner import plan_swing
from walker_ros.core.dynamics import guards, kernel
from walker_ros.core.dynamics.jit import AVAILABLE, njit
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.core.dynamics.swing_dynamics import swing_accelerations
from walker_ros.core.gait.step_map import stance_time

#: Shortest horizon before a valley's band ends, in control ticks (``smooth_torque``)
BAND_MIN_TICKS = 2.0


class SwingReference(Protocol):
    """What the torque needs of a swing plan (``SwingPlan``, ``ClearancePlan``)."""

    @property
    def step(self) -> int: ...
    @property
    def phi_strike(self) -> float: ...
    @property
    def duration(self) -> float: ...  # predicted time from mid-stance to the strike
    @property
    def slope_rad(self) -> float: ...
    def reference(
        self, t: float, theta: float, theta_dot: float
    ) -> tuple[float, float, float]: ...  # phi_des, phi_des', phi_des'' at t after mid-stance
    def band_end(self) -> float | None: ...  # a valley's band ends at this theta (or no band)


def make_plan(
    planner: str,
    step: int,
    phi_0: float,
    phi_dot_0: float,
    phi_strike: float,
    theta_dot_mid: float,
    slope_rad: float,
) -> SwingReference:
    """The plan of ``planner`` from the measured mid-stance state to the strike at
    ``phi_strike``; raises ``ValueError`` where the stance does not reach it."""
    if planner == "cubic":
        return plan_swing(step, phi_0, phi_dot_0, phi_strike, theta_dot_mid, slope_rad)
    return plan_to_strike(step, phi_0, phi_dot_0, phi_strike, theta_dot_mid, slope_rad)


@njit(cache=True, nogil=True)
def _stance_rk4(theta: float, theta_dot: float, h: float, slope_rad: float) -> tuple[float, float]:
    """One RK4 step of the stance pendulum theta'' = sin(theta - slope) (eq. 4, first line);
    compiled, as ``_stance_ahead``: six a tick (the same numbers as interpreted, bit for bit,
    test_swing_control.py)."""
    a1 = math.sin(theta - slope_rad)
    v2 = theta_dot + 0.5 * h * a1
    a2 = math.sin(theta + 0.5 * h * theta_dot - slope_rad)
    v3 = theta_dot + 0.5 * h * a2
    a3 = math.sin(theta + 0.5 * h * v2 - slope_rad)
    v4 = theta_dot + h * a3
    a4 = math.sin(theta + h * v3 - slope_rad)
    return (
        theta + h / 6.0 * (theta_dot + 2.0 * v2 + 2.0 * v3 + v4),
        theta_dot + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
    )


@njit(cache=True, nogil=True)
def _stance_ahead(
    theta: float, theta_dot: float, h: float, slope_rad: float
) -> tuple[float, float]:
    """The stance state ``h`` ahead (RK4 in steps of at most 0.05)."""
    n = max(1, math.ceil(h / 0.05))
    for _ in range(n):
        theta, theta_dot = _stance_rk4(theta, theta_dot, h / n, slope_rad)
    return theta, theta_dot


def plan_computed_torque(
    plan: SwingReference, t: float, theta: float, theta_dot: float, slope_rad: float
) -> float:
    """tau_ct(t) of the plan (eq. 4 solved for tau with phi'' = phi_des''), at stance state
    (theta, theta'), ``t`` after mid-stance."""
    phi_des, _, phi_ddot_des = plan.reference(t, theta, theta_dot)
    return swing_accelerations(theta, theta_dot, phi_des, slope_rad, 0.0)[1] - phi_ddot_des


def feedforward_torque(
    plan: SwingReference, t: float, dt: float, theta: float, theta_dot: float, slope_rad: float
) -> float:
    """Average of the plan's computed torque over the tick [t, t + dt] (Simpson's rule)."""
    th_m, thd_m = _stance_rk4(theta, theta_dot, 0.5 * dt, slope_rad)
    th_e, thd_e = _stance_rk4(th_m, thd_m, 0.5 * dt, slope_rad)
    return (
        plan_computed_torque(plan, t, theta, theta_dot, slope_rad)
        + 4.0 * plan_computed_torque(plan, t + 0.5 * dt, th_m, thd_m, slope_rad)
        + plan_computed_torque(plan, t + dt, th_e, thd_e, slope_rad)
    ) / 6.0


@lru_cache(maxsize=4096)
def _horizon_sums(horizon: float, dt: float) -> tuple[int, float, float, float]:
    """(n, S0, S1, S2) of ``horizon_correction``: they depend on the horizon and the tick only
    (the full horizon on all but a step's last ticks), so each pair is summed once."""
    n = max(1, math.ceil(horizon / dt - 1e-9))
    s0 = s1 = s2 = 0.0
    for j in range(n):
        h = dt if j < n - 1 else horizon - (n - 1) * dt
        c = horizon - j * dt - 0.5 * h
        s0 += h
        s1 += h * c
        s2 += h * c * c
    return n, s0, s1, s2


def horizon_correction(miss_phi: float, miss_phi_dot: float, horizon: float, dt: float) -> float:
    """First held correction u_0 of the least-energy program that cancels a predicted miss.

    The horizon [0, L] is cut into ticks j of length h_j (dt, the last one what is left), starting
    at s_j. Over it phi'' = (terms) - tau_ff - u, so a correction u_j held over tick j moves phi'
    at L by -h_j u_j and phi at L by -h_j c_j u_j, with c_j = L - s_j - h_j / 2 (the lever of tick
    j's impulse). ``miss_phi`` and ``miss_phi_dot`` are where phi and phi' would end at L minus the
    target, without correction. Minimising sum_j h_j u_j^2 subject to
    sum_j h_j u_j = miss_phi_dot and sum_j h_j c_j u_j = miss_phi gives (Lagrange) u_j = a + b c_j
    with
        [S0 S1] [a]   [miss_phi_dot]
        [S1 S2] [b] = [miss_phi    ],   S_i = sum_j h_j c_j^i.
    With one tick left only phi is matched: u_0 = miss_phi / (h_0 c_0).
    """
    n, s0, s1, s2 = _horizon_sums(horizon, dt)
    h0 = dt if n > 1 else horizon
    c0 = horizon - 0.5 * h0
    if n == 1:
        return miss_phi / (h0 * c0)
    det = s0 * s2 - s1 * s1
    a = (miss_phi_dot * s2 - miss_phi * s1) / det
    b = (s0 * miss_phi - s1 * miss_phi_dot) / det
    return a + b * c0


def time_to_strike(theta: float, theta_dot: float, phi_strike: float, slope_rad: float) -> float:
    """Time for the stance leg to go from ``theta`` (moving at ``theta_dot``) to the strike angle
    phi_k- / 2: eq. 17's integral taken from the current stance angle, with the mid-stance speed
    of the same stance energy; 0 once past it, nan if the stance does not get there."""
    if theta <= 0.5 * phi_strike:
        return 0.0
    mid_sq = theta_dot * theta_dot + 2.0 * (math.cos(theta - slope_rad) - math.cos(slope_rad))
    if not mid_sq > 0.0:
        return math.nan
    return stance_time(-math.sqrt(mid_sq), 0.5 * phi_strike, theta, slope_rad)


def smooth_torque(
    plan: SwingReference, t: float, dt: float, state: WalkerState, p: SwingControlParams
) -> float:
    """tau_ff + u for the tick [t, t + dt] (steps 1 and 2 of the module docstring)."""
    slope = plan.slope_rad
    th, thd, ph, phd = state
    tau_ff = feedforward_torque(plan, t, dt, th, thd, slope)
    phi_des, phi_dot_des, _ = plan.reference(t, th, thd)
    e, e_dot = ph - phi_des, phd - phi_dot_des
    horizon = p.correction_horizon
    band_end = plan.band_end()
    if band_end is not None and th > band_end and thd < 0.0:  # a valley's band ahead or here
        horizon = min(horizon, max((th - band_end) / -thd, BAND_MIN_TICKS * dt))
    left = plan.duration - t
    if left < 2.0 * horizon:  # near the planned strike: when does the stance really get there?
        left_measured = time_to_strike(th, thd, plan.phi_strike, slope)
        if not math.isnan(left_measured):
            left = left_measured
    if left > horizon:  # the plan's state one horizon ahead
        phi_end, phi_dot_end, _ = plan.reference(
            t + horizon, *_stance_ahead(th, thd, horizon, slope)
        )
        target, target_dot = phi_end, phi_dot_end
    else:  # the strike state, when the strike comes
        horizon = max(left, dt)
        phi_end, phi_dot_end, _ = plan.reference(
            t + horizon, *_stance_ahead(th, thd, horizon, slope)
        )
        target, target_dot = plan.phi_strike, 0.0
    # Following the plan from its own state, phi would end at phi_end; from the measured state it
    # ends e + horizon e' further (double-integrator error propagation).
    miss = e + horizon * e_dot + phi_end - target
    miss_dot = e_dot + phi_dot_end - target_dot
    return tau_ff + horizon_correction(miss, miss_dot, horizon, dt)


def tick_torque(
    plan: SwingReference,
    t: float,
    dt: float,
    state: WalkerState,
    slope_rad: float,
    p: SwingControlParams,
) -> float:
    """Hip torque for the tick [t, t + dt] after mid-stance, given the measured state at t."""
    tau = smooth_torque(plan, t, dt, state, p)
    if p.aim_strike:
        tau = aim_strike(
            *state, dt, slope_rad, tau, plan.phi_strike, 10.0 * p.torque_limit, p.max_substep
        )
    return max(-p.torque_limit, min(p.torque_limit, tau))


_STRIKE = (guards.SWING_FOOT_CONTACT,)
_UP = (1,)


@njit(cache=True, nogil=True)
def _miss(th, thd, ph, phd, horizon, slope, tau, target, at_strike, max_substep):
    """phi minus its target after ``horizon`` with ``tau`` held: at the tick end (no strike
    before it) or at the strike (``at_strike``); NaN where that target does not exist."""
    res = kernel.integrate(th, thd, ph, phd, horizon, slope, tau, _STRIKE, _UP, max_substep, False)
    struck = res[5] >= 0
    if struck != at_strike:
        return math.nan
    return res[2] - target


@njit(cache=True, nogil=True)
def _secant(th, thd, ph, phd, horizon, slope, target, at_strike, tau0, scale, limit, sub):
    """Secant iterations on the miss in torque; returns (converged, tau)."""
    m0 = _miss(th, thd, ph, phd, horizon, slope, tau0, target, at_strike, sub)
    if math.isnan(m0):
        return False, tau0
    if abs(m0) < 1e-14:
        return True, tau0
    tau1 = tau0 + m0 / scale
    for _ in range(20):
        m1 = _miss(th, thd, ph, phd, horizon, slope, tau1, target, at_strike, sub)
        if math.isnan(m1):  # stepped out of the region where the target exists: back off
            tau1 = 0.5 * (tau0 + tau1)
            continue
        if abs(m1) < 1e-14:
            return True, tau1
        if m1 == m0 or abs(tau1) > limit:
            return False, tau0
        tau0, tau1, m0 = tau1, tau1 - m1 * (tau1 - tau0) / (m1 - m0), m1
    return abs(m0) < 1e-9, tau1


@njit(cache=True, nogil=True)
def aim_strike(th, thd, ph, phd, dt, slope, tau0, phi_strike, limit, sub):
    """Step 3 (compiled): if, with ``tau0`` held, the strike comes within two ticks, the torque
    held up to it that makes it happen at ``phi_strike`` (phi moves ~ -t^2 / 2 per unit torque);
    otherwise ``tau0``. Integrates eq. 4 with the simulator's own integrator; ``limit`` bounds
    the search."""
    ahead = kernel.integrate(th, thd, ph, phd, 2.0 * dt, slope, tau0, _STRIKE, _UP, sub, False)
    if ahead[5] < 0:
        return tau0
    ok, tau = _secant(
        th, thd, ph, phd, 2.0 * dt, slope, phi_strike, True, tau0, 2.0 * dt * dt, limit, sub
    )
    return tau if ok else tau0


class SwingController:
    """The swing controller node's core: one plan per step command, one torque per tick. The
    torque is a function of the plan, the tick and the measured state only (no state carried
    from tick to tick), so a restarted controller, the ROS node and the in-process loop answer
    the same tick alike. With the ``clearance`` planner the swing after a strike follows the
    approach constraint, planned at the first tick after the strike from its measured state
    (``approach_torque``; ``active`` stays False until the next step's plan, as the protocol
    expects of a swing whose strike was seen)."""

    def __init__(self, params: SwingControlParams) -> None:
        self.params = params
        self.plan: SwingReference | None = None
        self.t_mid = 0.0
        self.active = False
        self.approach: SwingReference | None = None
        self.approach_due = False  # a strike was seen: plan the approach at the next tick
        self.strike_time: float | None = None  # ... at this time (None: not reported)

    def plan_step(
        self,
        step: int,
        phi_strike: float,
        theta_dot_mid: float,
        slope_est_rad: float,
        t_mid: float,
        measured_phi: float,
        measured_phi_dot: float,
    ) -> SwingReference:
        """Plan the swing of ``step`` from its mid-stance (time ``t_mid``) to the strike (after a
        valley whose pass comes after mid-stance: on from the approach's pass,
        ``swing_constraint.plan_to_strike_after_pass``)."""
        if self.params.planner == "clearance" and isinstance(self.approach, PassPlan):
            try:
                self.plan = plan_to_strike_after_pass(
                    self.approach, step, phi_strike, theta_dot_mid, slope_est_rad
                )
            except ValueError:
                self.plan = None
            if self.plan is not None:
                self.t_mid = t_mid
                self.active = True
                self.approach, self.approach_due = None, False
                return self.plan
        self.plan = make_plan(
            self.params.planner,
            step,
            measured_phi,
            measured_phi_dot,
            phi_strike,
            theta_dot_mid,
            slope_est_rad,
        )
        self.t_mid = t_mid
        self.active = True
        self.approach, self.approach_due = None, False
        return self.plan

    def on_strike(self, time: float | None = None) -> None:
        """The strike of the current step was seen (at ``time``, if the report says)."""
        self.active = False
        self.strike_time = time
        self.approach, self.approach_due = None, self.params.planner == "clearance"

    def torque(
        self,
        t: float,
        dt: float,
        measured: WalkerState,
        corner: tuple[float, float] | None = None,
    ) -> float:
        """The torque of the tick [t, t + dt]; ``corner`` = (vertex, slope) of the stance foot's
        corner if the caller knows it better than one state after the strike shows it (a state
        filter), for the approach planned at this tick."""
        if not self.active or self.plan is None:
            return self.approach_torque(t, dt, measured, corner)
        return tick_torque(
            self.plan, t - self.t_mid, dt, measured, self.plan.slope_rad, self.params
        )

    def approach_torque(
        self,
        t: float,
        dt: float,
        measured: WalkerState,
        corner: tuple[float, float] | None = None,
    ) -> float:
        """Between a strike and the next mid-stance: the torque that tracks the approach
        constraint (``clearance``; planned from the first measured state after the strike, on
        the slope of the last plan, through the bisector of the corner that state shows,
        ``swing_constraint.strike_vertex``), zero with the ``cubic`` planner or without an
        approach."""
        if not self.approach_due:
            return 0.0
        if self.approach is None:
            slope = self.plan.slope_rad if self.plan is not None else 0.0
            step = self.plan.step + 1 if self.plan is not None else 0
            # the corner under the stance foot, from this first state after the strike
            since = None if self.strike_time is None else t - self.strike_time
            if corner is not None:
                vertex, slope = corner
            else:
                vertex, slope = strike_vertex(*measured, slope, 1.05 * dt, elapsed=since)
            self.approach = plan_approach_at_corner(
                step,
                *measured,
                slope,
                vertex if not math.isnan(vertex) else 0.0,
                self.params.pass_rate,
            )
            if self.approach is None:  # (a state from before the strike: try the next one)
                return 0.0
        tau = smooth_torque(self.approach, 0.0, dt, measured, self.params)
        limit = self.params.torque_limit
        return max(-limit, min(limit, tau))


def prepare() -> None:
    """Load the compiled strike aim now (from the cache, compiling if there is none), so that the
    first control tick does not pay for it."""
    if AVAILABLE:
        aim_strike(-0.05, -0.35, -0.1, -0.5, 0.0157, 0.009, 0.0, -0.11, 500.0, 0.004)
        _stance_ahead(0.1, -0.3, 0.2, 0.009)


if __name__ == "__main__":  # python -m walker_ros.core.control.swing_control: warm the cache
    prepare()
