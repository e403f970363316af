"""Swing-leg virtual constraint that keeps the swing foot above the ground from strike to strike.

The paper's swing plan (``swing_planner``, sec. 3.3) is a cubic in time from mid-stance to the
commanded strike angle; it does not look at the stance leg, and the foot goes below the ground line
on most steps of rough terrain (the paper's Fig. 13 shows such dips), as does the passive swing
from the strike to mid-stance. Here the swing leg instead follows a *virtual constraint* on the
stance angle theta, the phase variable: phi = phi_des(theta), in the style of hybrid zero dynamics
(E. R. Westervelt, J. W. Grizzle, D. E. Koditschek, "Hybrid zero dynamics of planar biped
walkers", IEEE Trans. Autom. Control 48(1), 2003; E. R. Westervelt, J. W. Grizzle, C. Chevallereau,
J. H. Choi, B. Morris, "Feedback Control of Dynamic Bipedal Robot Locomotion", CRC Press, 2007,
ch. 5-6: outputs y = q_a - h_d(theta) of a monotone phase variable, driven to zero by the actuated
joint). With the swing-leg mass -> 0 the stance motion theta'' = sin(theta - gamma) (eq. 4) does
not see the swing leg, so the constraint changes neither the DCLF law's numbers (phi_k-, eq. 16)
nor the step timing: only the swing path and the hip torque.

**Where the foot is above the ground.** The foot height is h = cos(theta) - cos(theta - phi)
(``kinematics.swing_foot_height``), and h >= 0 iff phi (phi - 2 theta) >= 0. Writing

    phi_des(theta) = 2 theta + m(theta),

h >= 0 along the constraint iff m >= 0 where theta > 0 (the foot behind, or ahead once phi < 0)
and m <= 0 where theta < 0 (with phi_des <= 0 there); the legs can pass only at theta = 0, so
m(0) = phi_des(0) = 0 on a step that starts at a strike. Near mid-stance
h = cos(theta) (1 - cos m) + sin(theta) sin(m) ~ m'(0) theta^2: the slope m'(0) is the margin.

**Shape.** Each half of the step is one factor that has the sign by construction times the
exponential of a polynomial (positive for any coefficients):

    m(theta) = sigma theta (theta - a) exp(r(theta)) + b (a - theta) / a,

- *approach* (strike to mid-stance, theta in [0, a], sigma = -1, b = 0): planned at the first
  control tick after the strike from the measured state (theta_a, theta'_a, phi_a, phi'_a), so
  that the plan starts where the leg is: m(theta_a) = m_a = phi_a - 2 theta_a (>= 0: the impact
  gives phi'+ - 2 theta'+ = -(1 + cos phi-) theta'+ > 0, eq. 8) and
  m'(theta_a) = s_a = phi'_a / theta'_a - 2 (< 0). The root a = theta_a + m_a / (-s_a) >= theta_a
  (the strike angle, extrapolated) makes m(theta_a) = m_a hold with exp(r(theta_a)) = -s_a /
  theta_a, and m'(theta_a) = s_a with r'(theta_a) = -1 / theta_a; at mid-stance m(0) = 0,
  m'(0) = c (exp(r(0)) = c / a) and m''(0) = 0 (r'(0) = 1 / a): four conditions, r cubic
  (Hermite).
- *to the strike* (mid-stance to strike, theta in [a, 0] with a = theta_k- = phi_k- / 2 < 0,
  sigma = +1): planned at mid-stance from the measured (phi_0, phi'_0), like the cubic:
  m(0) = b = min(phi_0, 0) (the foot already ahead is allowed, one behind is not: from there the
  legs would pass with theta < 0 and the foot would dip), m'(0) = phi'_0 / theta'_0 - 2 (at least
  ``MIN_SLOPE``), m''(0) = 0, and at the strike m(a) = 0, m'(a) = -2 so that
  phi' = (2 + m') theta' = 0 there: the strike state (phi_k-, 0) that the strike aim expects
  (``swing_control.aim_strike``). Three conditions, r quadratic. Both terms of m are <= 0 on
  (a, 0), so is m.

The mid-stance slope c of the approach is chosen so that the legs pass at the relative rate
phi' - 2 theta' = c theta'_mid = -``pass_rate``, with theta'_mid the mid-stance speed the
measured stance energy gives. That rate is what a push at mid-stance can take: an impulse p
there changes theta' by -p and leaves phi' (phi = 0, ``impact.hip_impulse``), so right after it
phi' - 2 theta' = -pass_rate + 2 p, and the foot stays above the ground iff p <= pass_rate / 2.

**Valleys** (the derivation behind ``kinematics.least_valley_dip`` / ``valley_pass_dip``). At a
corner the ground behind the stance foot is the last stance's line, v = this slope minus the last
one's. In this stance's angles the foot is above the ground behind (phi > 0) iff phi >= 2 (theta -
v), ahead (phi < 0) iff phi <= 2 theta. At a ridge (v >= 0) a pass at any theta_p in [0, v] is
clear: the plan above (pass at mid-stance). At a valley (Delta = -v > 0) the band
0 < m < 2 Delta behind and the foot ahead before theta = 0 cannot both be avoided: on the pass
(phi = 0) theta_p <= -Delta is needed behind and theta_p >= 0 ahead (any line through a V's
vertex is below one arm). The deepest point of the swing-foot arc at a fixed theta is where phi
bisects: 1 - cos(theta + Delta) behind (phi = theta + Delta), 1 - cos(theta) ahead (phi = theta);
a path crosses the first at some theta >= theta_p and the second at some theta <= theta_p, so its
dip is at least min over theta_p of max(1 - cos(theta_p + Delta), 1 - cos(theta_p)) =
1 - cos(Delta / 2) ~ Delta^2 / 8, at theta_p = -Delta / 2 (the bisector of the corner), and only
in the limit of a pass at infinite relative leg speed. A straight pass phi = (2 + c)(theta -
theta_p) is, behind, (in small angles) phi (2 (theta - v) - phi) / 2 deep, at most
(2 + c) (theta_p + Delta)^2 / (2 c) (and (2 + c) theta_p^2 / (2 c) ahead): passing at mid-stance
(theta_p = 0) costs (2 + c) Delta^2 / (2 c), at the bisector (2 + c) Delta^2 / (8 c), four times
less. The plan at a valley (``PassPlan``): m = c (theta - theta_p) + Delta, straight over the band
|theta - theta_p| <= Delta / c, c at least ``VALLEY_PLAN_SLOPE`` (steeper than the
``kinematics.VALLEY_PASS_SLOPE`` the trip allowance assumes); above it the
approach shape shifted up by 2 Delta (m >= 2 Delta, the ground behind, by construction), below
it the shape to the strike (m <= 0, the ground ahead), both joining the line with m, m', m''
continuous. The corner is read from the first
state after the strike: integrated back (tau = 0) to the strike, phi - 2 theta = -2 v
(``strike_vertex``). A push at mid-stance while the pass is still ahead changes theta' and not
phi', so the foot leaves the constraint and the dip can exceed the straight pass's: planning
the pass at ``VALLEY_PLAN_SLOPE`` leaves that tracking error room inside the allowance of a pass
at ``VALLEY_PASS_SLOPE`` (a plan at the allowance's own slope has none: the tracking error alone
took a valley of random terrain seed 0 past it, ``test_sweep``). The band itself is short
(2 delta / c of stance angle, one or two control ticks), so an error left by a push just before
it is removed by the band's end, not over the usual correction horizon
(``swing_control.smooth_torque``, ``band_end``).

**Torque.** Along the constraint phi_des' = (2 + m') theta' and
phi_des'' = m'' theta'^2 + (2 + m') theta'' with theta'' = sin(theta - gamma) (chain rule; eq. 4,
first line); ``swing_control`` turns this reference into the same computed torque (eq. 4's phi''
line), tick feed-forward, horizon correction and strike aim as the cubic's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from walker_ros.core.dynamics.kinematics import VALLEY_PASS_SLOPE
from walker_ros.core.gait.step_map import time_mid_to_strike

#: The swing plans (``swing_control.make_plan``): this constraint (the default) and the paper's
#: cubic in time (``swing_planner``).
PLANNERS = ("clearance", "cubic")
DEFAULT_PLANNER = "clearance"

#: Default relative rate phi' - 2 theta' at which the legs pass at mid-stance (dimensionless,
#: 1 / sqrt(l / g)): a push at mid-stance up to half of it leaves the foot above the ground.
DEFAULT_PASS_RATE = 0.2

#: Least relative slope d(phi - 2 theta)/d theta of a valley pass as planned (``PassPlan``): one
#: and a half times the ``kinematics.VALLEY_PASS_SLOPE`` of the trip allowance (``allowed_dip``),
#: whose dip (2 + c) Delta^2 / (8 c) is then 1.2 times the plan's, the room for tracking errors.
VALLEY_PLAN_SLOPE = 1.5 * VALLEY_PASS_SLOPE

#: Least mid-stance slope m'(0) of a plan to the strike (a measured phi'_0 / theta'_0 - 2 below
#: it means the foot is already going below the ground: the plan then pulls it back up).
MIN_SLOPE = 1e-3


class _PhaseConstraint:
    """phi_des(theta) = 2 theta + m(theta) on the stance angle as phase: what a plan with a
    shape ``m`` (m, m', m'') and the ``slope_rad`` it was made for gives the swing controller."""

    slope_rad: float  # the slope the plan was made for: theta'' = sin(theta - slope)

    def m(self, theta: float) -> tuple[float, float, float]:
        raise NotImplementedError

    def band_end(self) -> float | None:
        """The stance angle at which a valley's band ends (``PassPlan``); None: no band."""
        return None

    def phi_des(self, theta: float) -> float:
        return 2.0 * theta + self.m(theta)[0]

    def reference(self, t: float, theta: float, theta_dot: float) -> tuple[float, float, float]:
        """(phi_des, phi_des', phi_des'') at stance state (theta, theta'); ``t`` is not used (the
        phase is theta)."""
        m, dm, ddm = self.m(theta)
        theta_ddot = math.sin(theta - self.slope_rad)
        return (
            2.0 * theta + m,
            (2.0 + dm) * theta_dot,
            ddm * theta_dot * theta_dot + (2.0 + dm) * theta_ddot,
        )


@dataclass(frozen=True)
class ClearancePlan(_PhaseConstraint):
    """phi_des(theta) = 2 theta + m(theta) (module docstring); ``reference`` as ``SwingPlan``'s."""

    step: int
    phi_strike: float  # 2 a for a plan to the strike; nan for an approach
    duration: float  # predicted time from mid-stance to the strike (inf for an approach)
    theta_dot_mid: float
    slope_rad: float  # slope the plan was made for (the estimate): theta'' = sin(theta - slope)
    sigma: float
    root: float  # a
    r: tuple[float, float, float, float]  # r(theta) = r0 + r1 theta + r2 theta^2 + r3 theta^3
    offset: float = 0.0  # b = m(0)
    origin: float = 0.0  # the shape is in xi = theta - origin (a valley's pass: ``PassPlan``)
    base: float = 0.0  # ... plus this constant
    fit_end: float = math.nan  # xi where the fit ends, other than 0 (nan: the root a)

    def m(self, theta: float) -> tuple[float, float, float]:
        """(m, m', m'') at ``theta``. The shape is fitted between xi = theta - origin = 0 and
        ``fit_end`` (an approach: the state it was planned from; to the strike: a); beyond
        either end it is continued by its tangent there. Past mid-stance that is the pass line
        m = c theta (the approach has m(0) = 0, m'(0) = c, m''(0) = 0, so the two agree to third
        order), past the strike phi = phi_k- held; the controller looks there one correction
        horizon ahead. The exponential of a cubic continued instead grows without bound, and
        for a shape fitted over a short span (a step that began almost at mid-stance, a slow
        walker at 1e-3 rad of sensor noise) it overflowed."""
        xi = theta - self.origin
        end = self.root if math.isnan(self.fit_end) else self.fit_end
        lo, hi = min(0.0, end), max(0.0, end)
        if xi < lo or xi > hi:
            edge = lo if xi < lo else hi
            m_e, dm_e, _ = self._shape(edge)
            return m_e + dm_e * (xi - edge), dm_e, 0.0
        return self._shape(xi)

    def _shape(self, theta: float) -> tuple[float, float, float]:
        r0, r1, r2, r3 = self.r
        a, sg = self.root, self.sigma
        r = r0 + theta * (r1 + theta * (r2 + theta * r3))
        dr = r1 + theta * (2.0 * r2 + 3.0 * theta * r3)
        ddr = 2.0 * r2 + 6.0 * theta * r3
        e = math.exp(r)
        s = sg * theta * (theta - a)
        ds = sg * (2.0 * theta - a)
        ddm = (2.0 * sg + 2.0 * ds * dr + s * (ddr + dr * dr)) * e
        m = s * e + self.offset * (a - theta) / a + self.base
        return m, (ds + s * dr) * e - self.offset / a, ddm


def mid_stance_speed(theta: float, theta_dot: float, slope_rad: float) -> float:
    """theta' at theta = 0 on the stance of this energy (eq. 4 conserves theta'^2 / 2 +
    cos(theta - slope)); nan if the stance does not get there."""
    sq = theta_dot * theta_dot + 2.0 * (math.cos(theta - slope_rad) - math.cos(slope_rad))
    return -math.sqrt(sq) if sq > 0.0 else math.nan


def plan_approach(
    step: int,
    theta: float,
    theta_dot: float,
    phi: float,
    phi_dot: float,
    slope_rad: float,
    pass_rate: float = DEFAULT_PASS_RATE,
) -> ClearancePlan | None:
    """The constraint from the measured state after a strike to mid-stance; None where there is
    no approach to plan (at or past mid-stance, or a stance that does not reach it)."""
    if not (theta > 0.0 and theta_dot < 0.0 and pass_rate > 0.0):
        return None
    td_mid = mid_stance_speed(theta, theta_dot, slope_rad)
    if math.isnan(td_mid):
        return None
    c = pass_rate / -td_mid
    return _approach_shape(
        step, theta, phi - 2.0 * theta, phi_dot / theta_dot - 2.0, c, td_mid, slope_rad
    )


def _approach_shape(
    step: int,
    theta: float,
    m_a: float,
    s_a: float,
    c: float,
    td_mid: float,
    slope_rad: float,
    origin: float = 0.0,
    base: float = 0.0,
) -> ClearancePlan:
    """The approach shape in xi = theta - ``origin`` (``theta`` here is xi at the plan's start):
    m = ``base`` + the module docstring's approach through (xi, m_a) with slope s_a there and
    (0, 0) with slope c, m''(0) = 0."""
    m_a = max(m_a, 0.0)
    s_a = min(s_a, -MIN_SLOPE)
    a = theta + m_a / -s_a
    # r: r(0) = ln(c / a), r'(0) = 1 / a, r(theta_a) = ln(-s_a / theta_a), r'(theta_a) = -1/theta_a
    r0, r1 = math.log(c / a), 1.0 / a
    big_a = math.log(-s_a / theta) - r0 - r1 * theta
    big_b = -1.0 / theta - r1
    r3 = (big_b * theta - 2.0 * big_a) / theta**3
    r2 = (3.0 * big_a - big_b * theta) / theta**2
    return ClearancePlan(
        step, math.nan, math.inf, td_mid, slope_rad, -1.0, a, (r0, r1, r2, r3), 0.0, origin, base,
        fit_end=theta,
    )  # fmt: skip


def plan_to_strike(
    step: int,
    phi_0: float,
    phi_dot_0: float,
    phi_strike: float,
    theta_dot_mid: float,
    slope_rad: float,
) -> ClearancePlan:
    """The constraint from mid-stance (measured phi_0, phi'_0; theta'_mid) to the strike at
    ``phi_strike`` (< 0) with phi' = 0 there. Same inputs as ``swing_planner.plan_swing``."""
    duration = time_mid_to_strike(theta_dot_mid, phi_strike, slope_rad)
    if not (duration > 0.0 and phi_strike < 0.0 and theta_dot_mid < 0.0):
        raise ValueError("the stance leg does not reach the commanded strike angle")
    a = 0.5 * phi_strike
    b = max(min(phi_0, 0.0), -1.5 * -a)  # ahead allowed (down to 1.5 |a|: exp(r(a)) > 0 below)
    c = max(phi_dot_0 / theta_dot_mid - 2.0, MIN_SLOPE)
    # m'(0) = |a| e^r(0) + b / |a| = c;  m'(a) = -|a| e^r(a) + b / |a| = -2  (sigma = +1, a < 0)
    e0 = max(c - b / -a, MIN_SLOPE) / -a
    ea = (2.0 + b / -a) / -a
    r0, r1 = math.log(e0), 1.0 / a  # r'(0) = 1 / a: m''(0) = 0
    r2 = (math.log(ea) - r0 - r1 * a) / (a * a)
    return ClearancePlan(
        step, phi_strike, duration, theta_dot_mid, slope_rad, 1.0, a, (r0, r1, r2, 0.0), b
    )


def start_swing_state(theta_dot_0: float, pass_rate: float = DEFAULT_PASS_RATE) -> tuple:
    """(phi_0, phi'_0) of a walk that starts at mid-stance on the constraint: the legs passing,
    phi = 0, at phi' - 2 theta' = -pass_rate."""
    return 0.0, 2.0 * theta_dot_0 - pass_rate


# -- the pass at a valley -----------------------------------------------------------------------
@dataclass(frozen=True)
class PassPlan(_PhaseConstraint):
    """The constraint at a valley corner of depth ``delta`` (module docstring, "Valleys"): the
    legs pass at theta_p = -delta / 2 on the straight line m = c (theta - theta_p) + delta, which
    covers the band |m - delta| < delta where the foot cannot be above the ground, and ``upper``
    (theta above the band: the approach shape, m >= 2 delta) and ``lower`` (below it: the shape
    to the strike, m <= 0; None for an approach, the line goes on) join it with m, m', m''
    continuous."""

    step: int
    phi_strike: float
    duration: float
    theta_dot_mid: float
    slope_rad: float
    theta_pass: float
    delta: float
    c: float
    upper: ClearancePlan
    lower: ClearancePlan | None = None

    def band_end(self) -> float:
        """theta_p - delta / c: below it the foot is over the ground ahead again."""
        return self.theta_pass - self.delta / self.c

    def m(self, theta: float) -> tuple[float, float, float]:
        w = self.delta / self.c
        if theta >= self.theta_pass + w:
            return self.upper.m(theta)
        if self.lower is not None and theta <= self.theta_pass - w:
            return self.lower.m(theta)
        return self.c * (theta - self.theta_pass) + self.delta, self.c, 0.0


def plan_approach_at_corner(
    step: int,
    theta: float,
    theta_dot: float,
    phi: float,
    phi_dot: float,
    slope_rad: float,
    vertex_rad: float,
    pass_rate: float = DEFAULT_PASS_RATE,
) -> ClearancePlan | PassPlan | None:
    """``plan_approach`` on a stance whose foot is at a corner ``vertex_rad`` (this stance's slope
    minus the last one's, ``strike_vertex``): at a valley the ``PassPlan`` through the bisector,
    passing at a relative slope of at least ``VALLEY_PLAN_SLOPE``; else the pass at
    mid-stance."""
    delta = -vertex_rad
    plain = plan_approach(step, theta, theta_dot, phi, phi_dot, slope_rad, pass_rate)
    if plain is None or not delta > 0.0:
        return plain
    c = max(pass_rate / -plain.theta_dot_mid, VALLEY_PLAN_SLOPE)
    theta_p = -0.5 * delta
    origin = theta_p + delta / c
    if not theta > origin:
        return plain
    upper = _approach_shape(
        step,
        theta - origin,
        phi - 2.0 * theta - 2.0 * delta,
        phi_dot / theta_dot - 2.0,
        c,
        plain.theta_dot_mid,
        slope_rad,
        origin,
        2.0 * delta,
    )
    return PassPlan(
        step, math.nan, math.inf, plain.theta_dot_mid, slope_rad, theta_p, delta, c, upper
    )


def plan_to_strike_after_pass(
    approach: PassPlan,
    step: int,
    phi_strike: float,
    theta_dot_mid: float,
    slope_rad: float,
) -> PassPlan:
    """The plan of a step whose approach passes after mid-stance (a valley): the approach's
    shape and line, then from the end of the line the module docstring's shape to the strike
    (b = 0, slope c there), which ends at phi_strike with phi' = 0."""
    duration = time_mid_to_strike(theta_dot_mid, phi_strike, slope_rad)
    if not (duration > 0.0 and phi_strike < 0.0 and theta_dot_mid < 0.0):
        raise ValueError("the stance leg does not reach the commanded strike angle")
    c, delta = approach.c, approach.delta
    origin = approach.theta_pass - delta / c
    a = 0.5 * phi_strike - origin  # the strike in xi = theta - origin
    if not a < 0.0:
        raise ValueError("the commanded strike is inside the valley's pass")
    e0 = c / -a
    ea = 2.0 / -a
    r0, r1 = math.log(e0), 1.0 / a
    r2 = (math.log(ea) - r0 - r1 * a) / (a * a)
    lower = ClearancePlan(
        step, phi_strike, duration, theta_dot_mid, slope_rad, 1.0, a, (r0, r1, r2, 0.0), 0.0,
        origin,
    )  # fmt: skip
    return PassPlan(
        step,
        phi_strike,
        duration,
        theta_dot_mid,
        slope_rad,
        approach.theta_pass,
        delta,
        c,
        approach.upper,
        lower,
    )


def _passive_rate(x: tuple[float, float, float, float], slope_rad: float) -> tuple:
    th, thd, ph, phd = x
    s = math.sin(th - slope_rad)
    return thd, s, phd, math.sin(ph) * (thd * thd - math.cos(th - slope_rad)) + s


def _rk4_passive(x: tuple, h: float, slope_rad: float) -> tuple:
    k1 = _passive_rate(x, slope_rad)
    k2 = _passive_rate(tuple(a + 0.5 * h * b for a, b in zip(x, k1, strict=True)), slope_rad)
    k3 = _passive_rate(tuple(a + 0.5 * h * b for a, b in zip(x, k2, strict=True)), slope_rad)
    k4 = _passive_rate(tuple(a + h * b for a, b in zip(x, k3, strict=True)), slope_rad)
    return tuple(
        a + h / 6.0 * (p + 2.0 * q + 2.0 * r + u)
        for a, p, q, r, u in zip(x, k1, k2, k3, k4, strict=True)
    )


def strike_vertex(
    theta: float,
    theta_dot: float,
    phi: float,
    phi_dot: float,
    slope_rad: float,
    max_back: float,
    h: float = 0.002,
    elapsed: float | None = None,
) -> tuple[float, float]:
    """(corner, slope): the terrain corner at the stance foot (this stance's slope minus the last
    one's), from a state measured at most ``max_back`` after the strike with zero hip torque
    since (the rest of the strike's tick): the passive swing (eq. 4, tau = 0) is integrated
    back (RK4, steps of at most ``h``) to where the impact relation phi' = (1 - cos phi) theta'
    (eq. 8) holds, and there phi = 2 (theta - vertex) (eq. 6 with the stance angle carried
    across the corner: phi - 2 theta = -2 vertex); the slope is ``slope_rad`` or, with
    ``elapsed``, the new stance's found as below. Corner nan if the relation does not hold
    within ``max_back``.

    With ``elapsed`` (the time since the strike, known from the strike report) the state is
    integrated back exactly that long, and the slope of the new stance, which the controller does
    not know yet, is the one that makes the impact relation hold there (secant iterations from
    ``slope_rad``): a wrong slope moves the velocities by about its error times ``elapsed``, and
    the root of the impact relation would move with them."""
    x: tuple = (theta, theta_dot, phi, phi_dot)

    def g(x: tuple) -> float:
        return x[3] - (1.0 - math.cos(x[2])) * x[1]

    if elapsed is not None and 0.0 <= elapsed <= max_back:
        n_e = max(1, math.ceil(elapsed / h))

        def back(slope: float) -> tuple:
            y = x
            for _ in range(n_e):
                y = _rk4_passive(y, -elapsed / n_e, slope)
            return y

        s0, s1 = slope_rad, slope_rad + 0.01
        g0_, g1_ = g(back(s0)), g(back(s1))
        for _ in range(12):
            if g1_ == g0_ or abs(g1_) < 1e-14:
                break
            s0, s1, g0_ = s1, s1 - g1_ * (s1 - s0) / (g1_ - g0_), g1_
            g1_ = g(back(s1))
        ok = abs(g1_) < 1e-9 and abs(s1 - slope_rad) < 0.5
        z = back(s1) if ok else back(slope_rad)
        return z[0] - 0.5 * z[2], (s1 if ok else slope_rad)

    g0 = g(x)
    n = max(1, math.ceil(max_back / h))
    step_h = max_back / n
    for _ in range(n):
        y = _rk4_passive(x, -step_h, slope_rad)
        if (g(y) > 0.0) != (g0 > 0.0) or g(y) == 0.0:
            lo, hi = 0.0, step_h  # back from x: g has g0's sign at lo, not at hi
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if (g(_rk4_passive(x, -mid, slope_rad)) > 0.0) == (g0 > 0.0):
                    lo = mid
                else:
                    hi = mid
            z = _rk4_passive(x, -0.5 * (lo + hi), slope_rad)
            return z[0] - 0.5 * z[2], slope_rad
        x = y
    return math.nan, slope_rad
