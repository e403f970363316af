"""The discrete-control-Lyapunov-function step law (paper eq. 11-15).

V_k = (theta'_k - theta'_ideal)^2 (eq. 11). The law requires V_{k+1} = (1 - lambda) V_k (eq. 13),
hence V_k = V_0 (1 - lambda)^k. The paper's eq. 14-15 print V_0 e^{-lambda k} and
k = (2 / lambda) ln(|e_0| / |e_k|), which agree with eq. 13 only for small lambda;
``steps_to_converge`` gives both.

Of the two solutions e_{k+1} = +-sqrt(1 - lambda) e_k we take the one of the same sign: the error
decays monotonically, without overshoot. The next mid-stance velocity is then reached through the
map of eq. 16 with one actuator:

- downhill (``slope > flat_slope_threshold_rad``): the step angle phi_k- with no push-off. The map
  is not monotonic in phi (long steps lose more at impact than they gain from the slope), so there
  can be two step angles that work; we take the root nearest the reference gait's step angle, i.e.
  the branch the reference gait lies on, which keeps the steps near the reference gait;
- flat and uphill: the nominal step angle, with the push-off of eq. 18.

When no exact solution lies within the limits the command saturates at the admissible value that
comes closest and says so (``saturated`` and ``reason``).

The robust walker (README "Robust walking") also chooses each push-off again at its contact,
with the ground just measured: ``contact_push_off`` (eq. R1: eq. 18 with the measured theta'-;
eq. R2: the floor that gets the new stance leg over the vertical).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from walker_ros.core.declared import check_fields, declaration, declared
from walker_ros.core.gait.step_map import (
    next_theta_dot_mid,
    next_theta_dot_mid_and_slope,
    next_theta_dot_mid_array,
    push_off_between,
    push_off_for,
    speed_after_strike_for,
    speed_to_clear_vertical,
)


def _optimize():
    """scipy.optimize, imported where the law is solved: importing it costs ~0.35 s, which every
    process that only reads ``DclfParams`` (each node, the launcher) paid at start (#20)."""
    import scipy.optimize

    return scipy.optimize


def prepare() -> None:
    """Import the solver now, so that a node's first step command does not pay for it."""
    _optimize()


@dataclass(frozen=True)
class DclfParams:
    """The DCLF law's settings; each declared once here (``core.declared``: the dclf node's
    parameters, the scenario's ``lambda`` and the docs take their default and range from it)."""

    lambda_: float = declared(
        0.5,
        "DCLF convergence rate: V_{k+1} = (1 - lambda) V_k (eq. 13; the paper uses 0.2 .. 0.7)",
        range=(0.001, 0.999),
    )
    phi_min_rad: float = declared(
        -1.0, "longest step: most negative hip angle at strike", unit="rad", range=(-1.5, -0.01)
    )
    phi_max_rad: float = declared(
        -0.05, "shortest step: least negative hip angle at strike", unit="rad", range=(-1.5, -0.01)
    )
    push_off_max: float = declared(
        0.6, "largest push-off impulse", unit="M sqrt(g l)", range=(0.0, 2.0)
    )
    flat_slope_threshold_rad: float = declared(
        0.0005,
        "at or below this slope estimate: the nominal gait with push-off (push-off regime)",
        unit="rad",
        range=(0.0, 0.3),
    )
    grid_points: int = 64  # samples of the step-angle range for root bracketing
    # push-off at contact (the robust walker, ``contact_push_off``):
    contact_slope_tolerance_rad: float = declared(
        0.001,
        "push-off at contact: re-plan it (eq. R1) when the ground measured there differs from "
        "the step command's by more than this",
        unit="rad",
        range=(0.0, 0.3),
    )
    vertical_speed_min: float = declared(
        0.02,
        "push-off at contact: least |theta'| left when the new stance leg passes the vertical "
        "(eq. R2; 0: no floor)",
        unit="sqrt(g/l)",
        range=(0.0, 1.0),
    )

    def __post_init__(self) -> None:
        check_fields(self)
        if not self.phi_min_rad < self.phi_max_rad < 0.0:
            raise ValueError("step-angle limits must satisfy phi_min < phi_max < 0")


#: The DCLF rate's declaration (default, range): the one place to change them.
LAMBDA = declaration(DclfParams, "lambda_")


@dataclass(frozen=True)
class StepCommand:
    step: int
    phi_strike: float  # commanded inter-leg angle at heel strike (< 0)
    push_off: float
    theta_dot_mid: float  # measured mid-stance velocity of this step
    theta_dot_ref: float
    theta_dot_target: float  # theta'_{k+1} the law asks for
    theta_dot_predicted: float  # theta'_{k+1} the map predicts for the command
    v_k: float
    v_next_predicted: float
    slope_est_rad: float
    saturated: bool
    regime: str  # "step_length" or "push_off"
    reason: str


def lyapunov(theta_dot: float, theta_dot_ref: float) -> float:
    """V = (theta' - theta'_ideal)^2 (eq. 11)."""
    e = theta_dot - theta_dot_ref
    return e * e


def target_velocity(theta_dot_mid, theta_dot_ref, lambda_):
    """theta'_{k+1} with V_{k+1} = (1 - lambda) V_k and no overshoot (eq. 13), for floats or
    arrays."""
    rate = np.sqrt(1.0 - lambda_) if isinstance(lambda_, np.ndarray) else math.sqrt(1.0 - lambda_)
    return theta_dot_ref + rate * (theta_dot_mid - theta_dot_ref)


def envelope_exact(v0: float, lambda_: float, k: int) -> float:
    """V_k = V_0 (1 - lambda)^k (eq. 13 applied k times)."""
    return v0 * (1.0 - lambda_) ** k


def envelope_paper(v0: float, lambda_: float, k: int) -> float:
    """V_k = V_0 e^{-lambda k} as printed in eq. 14 (an approximation of eq. 13)."""
    return v0 * math.exp(-lambda_ * k)


def steps_to_converge(e0: float, ek: float, lambda_: float) -> tuple[float, float]:
    """Steps for |e| to fall from ``e0`` to ``ek``: (exact from eq. 13, paper's eq. 15)."""
    ratio = math.log(abs(e0) / abs(ek))
    return 2.0 * ratio / -math.log(1.0 - lambda_), 2.0 * ratio / lambda_


def _gap(td: float, phi: float, slope: float, target_sq: float) -> tuple[float, float]:
    """Eq. 16 in squared form: (theta'_{k+1}^2 - target^2, a^2).

    theta'_{k+1} = -sqrt(b2) with b2 = a^2 cos^2(phi) - 2 (cos(slope) - cos(phi/2 + slope)) and
    a^2 = theta'_k^2 + 2 (cos(slope) - cos(phi/2 - slope)); where a^2 > 0 and cos(phi) > 0 (so
    theta'+ = -a cos(phi) < 0) eq. 16 = target < 0 is exactly b2 = target^2. Unlike eq. 16 itself
    (nan where the next mid-stance is not reached, with an infinite slope at that edge), the gap is
    analytic in phi, so it can be bracketed right up to the edge of the region eq. 16 covers."""
    c0 = math.cos(slope)
    a2 = td * td + 2.0 * (c0 - math.cos(0.5 * phi - slope))
    cp = math.cos(phi)
    return a2 * cp * cp - 2.0 * (c0 - math.cos(0.5 * phi + slope)) - target_sq, a2


def gap_curvature_bound(td, slope, phi_min: float, phi_max: float):
    """An upper bound of |d^2 gap / d phi^2| over [phi_min, phi_max] (floats or arrays).

    gap = A C + B - target^2 with A = a^2, C = cos^2(phi), B = 2 (cos(phi/2 + slope) - cos(slope)):
    |A''| <= 1/2, |A'| = |sin(phi/2 - slope)| <= x, |A| <= theta'^2 + x^2 (2 |cos(s) - cos(u)| <=
    u^2 for |u| >= |s|), |C| <= 1, |C'| <= 1, |C''| <= 2, |B''| <= 1/2, with
    x = max |phi| / 2 + |slope|; so |gap''| <= 1 + 2 x + 2 (theta'^2 + x^2)."""
    x = 0.5 * max(abs(phi_min), abs(phi_max)) + abs(slope)
    return 1.01 * (1.0 + 2.0 * x + 2.0 * (td * td + x * x)) + 1e-12


def _may_dip(g0, g1, c):
    """Whether a function with values g0, g1 >= 0 (the same sign, taken positive) at the ends of
    a cell of width h and |second derivative| <= M can reach zero inside (c = M h^2 / 2; floats
    or arrays): it stays above its lower bound q(t) = g0 + (g1 - g0) t - c t (1 - t), t in
    [0, 1], whose minimum is at t* = 1/2 - (g1 - g0) / (2 c)."""
    t = 0.5 - (g1 - g0) / (2.0 * c)
    return (t > 0.0) & (t < 1.0) & (g0 + (g1 - g0) * t - c * t * (1.0 - t) <= 0.0)


def step_angle_roots(td: float, target: float, slope: float, p: DclfParams) -> list[float]:
    """Every step angle in [phi_min, phi_max] at which eq. 16 (no push-off) gives ``target``.

    The gap of ``_gap`` is sampled on ``grid_points`` angles; each cell with a sign change holds a
    root (Brent's method); a cell without one can still hold two roots only if its gap comes
    close enough to zero for its curvature (``gap_curvature_bound``, ``_may_dip``), and such
    cells are halved until they show a sign change or the bound rules a root out. Where eq. 16
    is undefined at one end of a cell (a^2 <= 0: the stance leg does not reach the strike angle;
    only uphill) the edge is found by bisection and the cell cut there. So no root with a sign
    change is missed."""
    if not target < 0.0:
        return []
    t2 = target * target
    lo, hi = max(p.phi_min_rad, -0.5 * math.pi), p.phi_max_rad
    if not lo < hi:
        return []
    curv = gap_curvature_bound(td, slope, lo, hi)
    n = p.grid_points
    xs = [lo + (hi - lo) * i / (n - 1) for i in range(n)]
    vs = [_gap(td, x, slope, t2) for x in xs]

    def gap(x: float) -> float:
        return _gap(td, x, slope, t2)[0]

    def a_sq(x: float) -> float:
        return _gap(td, x, slope, t2)[1]

    roots: list[float] = []
    cells = [(xs[i], vs[i], xs[i + 1], vs[i + 1], 0) for i in range(n - 2, -1, -1)]
    a_min_at = 2.0 * slope  # a^2 is smallest at phi = 2 slope (its only extremum here)
    while cells:
        x0, (g0, a0), x1, (g1, a1), depth = cells.pop()
        if a0 <= 0.0 and a1 <= 0.0:
            continue
        if a0 <= 0.0 or a1 <= 0.0:  # the edge of eq. 16's region: cut the cell there
            xb = _optimize().brentq(a_sq, x0, x1, xtol=1e-15, rtol=1e-15, maxiter=200)
            vb = _gap(td, xb, slope, t2)
            cells.append(
                (xb, vb, x1, (g1, a1), depth) if a1 > 0.0 else (x0, (g0, a0), xb, vb, depth)
            )
            continue
        if x0 < a_min_at < x1 and a_sq(a_min_at) <= 0.0:
            vm = _gap(td, a_min_at, slope, t2)
            cells.append((a_min_at, vm, x1, (g1, a1), depth))
            cells.append((x0, (g0, a0), a_min_at, vm, depth))
            continue
        if g0 == 0.0:
            roots.append(x0)
        elif g0 * g1 < 0.0:
            roots.append(_optimize().brentq(gap, x0, x1, xtol=1e-15, rtol=1e-15, maxiter=200))
        elif depth < 60 and _may_dip(abs(g0), abs(g1), 0.5 * curv * (x1 - x0) ** 2):
            xm = 0.5 * (x0 + x1)
            vm = _gap(td, xm, slope, t2)
            cells.append((xm, vm, x1, (g1, a1), depth + 1))
            cells.append((x0, (g0, a0), xm, vm, depth + 1))
    if vs[-1][0] == 0.0 and vs[-1][1] > 0.0:
        roots.append(xs[-1])
    return [r for r in roots if not math.isnan(next_theta_dot_mid(td, r, 0.0, slope))]


def _step_length_command(
    step: int,
    theta_dot_mid: float,
    theta_dot_ref: float,
    target: float,
    slope: float,
    phi_ref: float,
    p: DclfParams,
) -> tuple[float, float, bool, str]:
    def f(phi: float) -> float:
        return next_theta_dot_mid(theta_dot_mid, phi, 0.0, slope) - target

    roots = step_angle_roots(theta_dot_mid, target, slope, p)
    if roots:
        phi = min(roots, key=lambda r: abs(r - phi_ref))
        branch = "the reference branch" if len(roots) > 1 else "the only solution"
        return phi, 0.0, False, f"exact ({branch} of {len(roots)})"
    # No exact solution: come as close as the limits allow.
    n = p.grid_points
    grid = [p.phi_min_rad + (p.phi_max_rad - p.phi_min_rad) * i / (n - 1) for i in range(n)]
    vals = [f(x) for x in grid]
    finite = [(abs(v), x) for x, v in zip(grid, vals, strict=True) if not math.isnan(v)]
    if not finite:
        return p.phi_max_rad, 0.0, True, "saturated: no step angle reaches the next mid-stance"
    _, x_best = min(finite)
    i = grid.index(x_best)
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, n - 1)]
    res = _optimize().minimize_scalar(
        lambda x: abs(f(x)) if not math.isnan(f(x)) else 1e9,
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-12},
    )
    phi = float(res.x) if abs(f(float(res.x))) <= abs(f(x_best)) else x_best
    return phi, 0.0, True, "saturated: no step angle within limits gives V_{k+1} = (1-lambda) V_k"


def dclf_step_command(
    step: int,
    theta_dot_mid: float,
    theta_dot_ref: float,
    slope_est_rad: float,
    phi_ref: float,
    params: DclfParams,
    regime: str | None = None,
) -> StepCommand:
    """Choose the step (phi_k-, push-off) that makes V_{k+1} = (1 - lambda) V_k (eq. 11-13).

    ``phi_ref`` is the reference gait's step angle: the branch choice downhill, and the step angle
    of the push-off regime on flat and uphill ground. ``regime`` ("step_length" or "push_off")
    is the reference gait's (the robust walker: the law and its reference never disagree on the
    regime, even when a noisy estimate sits at the flat threshold); None: from the estimate and
    ``flat_slope_threshold_rad`` (the paper's walker).
    """
    target = target_velocity(theta_dot_mid, theta_dot_ref, params.lambda_)
    if regime not in (None, "step_length", "push_off"):
        raise ValueError(f"regime must be step_length or push_off, got {regime!r}")
    downhill = (
        slope_est_rad > params.flat_slope_threshold_rad
        if regime is None
        else (regime == "step_length")
    )
    if downhill:
        regime = "step_length"
        phi, push, saturated, reason = _step_length_command(
            step, theta_dot_mid, theta_dot_ref, target, slope_est_rad, phi_ref, params
        )
    else:
        regime = "push_off"
        phi = min(max(phi_ref, params.phi_min_rad), params.phi_max_rad)
        push = push_off_for(theta_dot_mid, phi, target, slope_est_rad)  # eq. 18
        saturated, reason = False, "exact"
        if math.isnan(push) or push < 0.0:
            push, saturated = 0.0, True
            reason = "saturated: the target needs a braking push-off (< 0); push-off set to 0"
        elif push > params.push_off_max:
            push, saturated = params.push_off_max, True
            reason = f"saturated: push-off limited to {params.push_off_max}"
    predicted = next_theta_dot_mid(theta_dot_mid, phi, push, slope_est_rad)
    return StepCommand(
        step=step,
        phi_strike=phi,
        push_off=push,
        theta_dot_mid=theta_dot_mid,
        theta_dot_ref=theta_dot_ref,
        theta_dot_target=target,
        theta_dot_predicted=predicted,
        v_k=lyapunov(theta_dot_mid, theta_dot_ref),
        v_next_predicted=lyapunov(predicted, theta_dot_ref)
        if not math.isnan(predicted)
        else math.inf,
        slope_est_rad=slope_est_rad,
        saturated=saturated,
        regime=regime,
        reason=reason,
    )


@dataclass(frozen=True)
class ContactPushOff:
    """The push-off chosen at the contact that ends ``step`` (``contact_push_off``)."""

    step: int
    push_off: float
    planned_push_off: float  # the mid-stance command's
    push_off_replan: float  # eq. R1 (nan when the command's ground was right)
    push_off_floor: float  # eq. R2
    theta_dot_target: float  # theta'_{k+1} the push-off aims at (the command's target)
    slope_est_rad: float  # the ground just measured at this contact
    saturated: bool
    reason: str


def contact_push_off(
    command: StepCommand,
    theta_dot_before: float,
    phi_strike: float,
    stance_angle_to_gravity: float,
    slope_est_rad: float,
    params: DclfParams,
) -> ContactPushOff:
    """The push-off of step k chosen at its contact, when both feet are on the ground, the ground
    of the new stance has just been measured (``slope_est_rad``, the estimate after this strike)
    and the impact has not happened yet (the robust walker; README "Robust walking").

    The mid-stance command of step k was made with the slope measured at strike k - 1; when the
    ground under the landing foot differs (by more than ``contact_slope_tolerance_rad``), that
    plan no longer reaches the target. Two push-offs are computed from what is measured now,
    with no prediction (a = |theta'-| measured, phi- and beta- = theta- - slope measured):

    - R1 (re-plan, eq. 18 with a measured): P1 = (cos(phi) a - b) / sin(phi), b the |theta'+|
      that reaches the command's target theta'_{k+1} on the slope just measured;
    - R2 (floor): the new stance leg starts at alpha+ = beta- - phi- from the vertical (it is the
      old swing leg), a slope-free angle; passing the vertical with ``vertical_speed_min`` left
      needs |theta'+| >= sqrt(v_min^2 + 2 (1 - cos alpha+)) (``speed_to_clear_vertical``), so
      P2 = (cos(phi) a - that) / sin(phi).

    P = max(P1 (or the command's push-off if the ground was as planned), P2), within
    [0, push_off_max]; ``saturated`` when a limit cut it (P1 < 0: the new ground gives more
    energy than the target and a push-off cannot brake)."""
    a = abs(theta_dot_before)
    planned = command.push_off
    replan = abs(slope_est_rad - command.slope_est_rad) > params.contact_slope_tolerance_rad
    p1 = math.nan
    wanted = planned
    if replan:
        b = speed_after_strike_for(command.theta_dot_target, phi_strike, slope_est_rad)
        p1 = push_off_between(a, b, phi_strike)
        wanted = p1
    alpha = stance_angle_to_gravity - phi_strike
    p2 = push_off_between(a, speed_to_clear_vertical(alpha, params.vertical_speed_min), phi_strike)
    push = max(wanted, p2) if math.isfinite(wanted) else p2
    saturated, reason = False, "planned push-off" if not replan else "re-planned (eq. R1)"
    if p2 > wanted:
        reason = "floor: clear the vertical (eq. R2)"
    if not math.isfinite(push):
        push, saturated, reason = params.push_off_max, True, "no finite push-off: the largest"
    elif push < 0.0:
        if push < -1e-9:
            saturated = True
            reason = "saturated: the new ground needs a braking push-off (< 0); push-off set to 0"
        push = 0.0
    elif push > params.push_off_max:
        push, saturated = params.push_off_max, True
        reason = f"saturated: push-off limited to {params.push_off_max}"
    return ContactPushOff(
        step=command.step,
        push_off=push,
        planned_push_off=planned,
        push_off_replan=p1,
        push_off_floor=p2,
        theta_dot_target=command.theta_dot_target,
        slope_est_rad=slope_est_rad,
        saturated=saturated,
        reason=reason,
    )


def newton_step_angle(
    td: float, target: float, slope: float, phi_ref: float, p: DclfParams
) -> float | None:
    """The fast path of the step-length law: Newton on eq. 16 = target from phi_ref with the
    analytic derivative; None if it does not converge within the limits (then
    ``dclf_step_command``'s bracketing search is the answer)."""
    phi = min(max(phi_ref, p.phi_min_rad), p.phi_max_rad)
    for _ in range(30):
        f, df = next_theta_dot_mid_and_slope(td, phi, slope)
        if math.isnan(f) or df == 0.0:
            return None
        step = (f - target) / df
        phi -= step
        if not p.phi_min_rad <= phi <= p.phi_max_rad:
            return None
        if abs(step) < 1e-15:
            return phi
    return phi if abs(next_theta_dot_mid_and_slope(td, phi, slope)[0] - target) < 1e-13 else None


def step_angle_array(
    theta_dot_mid: np.ndarray,
    target: np.ndarray,
    slope: np.ndarray,
    phi_ref: np.ndarray,
    p: DclfParams,
    bisections: int = 8,
    newton: int = 4,
) -> tuple[np.ndarray, np.ndarray]:
    """``dclf_step_command``'s step angle downhill for arrays of walkers: eq. 16 = target (the
    root nearest phi_ref, the same branch rule and limits), and a saturation flag.

    The squared form of eq. 16 (``_gap``) is sampled on the same grid as ``step_angle_roots``; a
    walker whose sampled gap proves every root bracketed (no cell without a sign change comes
    within the curvature bound of zero, and eq. 16 is defined on the whole range: slope > 0) gets
    the bracket nearest phi_ref narrowed by bisection and finished by Newton steps kept inside
    it (quadratic convergence to about 1e-15); any other walker (rare) is solved by
    ``step_angle_roots`` itself, so the two never disagree on whether a root exists."""
    n = theta_dot_mid.shape[0]
    rows = np.arange(n)
    lo_lim = max(p.phi_min_rad, -0.5 * math.pi)
    grid = np.linspace(lo_lim, p.phi_max_rad, p.grid_points)
    h = grid[1] - grid[0]
    ch, sh, c2 = np.cos(0.5 * grid), np.sin(0.5 * grid), np.cos(grid) ** 2
    cs, ss = np.cos(slope)[:, None], np.sin(slope)[:, None]
    t2 = (target * target)[:, None]
    c_minus = ch[None, :] * cs + sh[None, :] * ss  # cos(phi/2 - slope)
    c_plus = ch[None, :] * cs - sh[None, :] * ss  # cos(phi/2 + slope)
    a2 = (theta_dot_mid * theta_dot_mid)[:, None] + 2.0 * (cs - c_minus)
    g = a2 * c2[None, :] - 2.0 * (cs - c_plus) - t2
    g0, g1 = g[:, :-1], g[:, 1:]
    bracket = g0 * g1 <= 0.0
    curv = gap_curvature_bound(theta_dot_mid, np.abs(slope), lo_lim, p.phi_max_rad)
    dips = _may_dip(np.abs(g0), np.abs(g1), (0.5 * curv * h * h)[:, None])
    hard = (~(slope > 0.0)) | ~(target < 0.0) | np.any(dips & ~bracket, axis=1)
    mid = 0.5 * (grid[:-1] + grid[1:])
    dist = np.where(bracket, np.abs(mid[None, :] - phi_ref[:, None]), np.inf)
    j = np.argmin(dist, axis=1)
    has = np.isfinite(dist[rows, j])
    lo, hi = grid[j].copy(), grid[j + 1].copy()
    glo = g[rows, j]
    td, sl, tg = theta_dot_mid, slope, target * target
    for _ in range(bisections):
        m = 0.5 * (lo + hi)
        gm = _gap_array(td, m, sl, tg)
        left = np.sign(gm) == np.sign(glo)
        lo = np.where(left, m, lo)
        glo = np.where(left, gm, glo)
        hi = np.where(left, hi, m)
    phi = 0.5 * (lo + hi)
    for _ in range(newton):
        gm, dgm = _gap_and_slope_array(td, phi, sl, tg)
        with np.errstate(invalid="ignore", divide="ignore"):
            phi = np.clip(phi - gm / dgm, lo, hi)
    # No root in the limits: the admissible grid angle that comes closest (saturated).
    miss = np.flatnonzero(~has)
    if miss.size:
        f = next_theta_dot_mid_array(
            theta_dot_mid[miss, None], grid[None, :], 0.0, slope[miss, None]
        )
        absf = np.where(np.isfinite(f), np.abs(f - target[miss, None]), np.inf)
        phi[miss] = grid[np.argmin(absf, axis=1)]
    sat = ~has
    for i in np.flatnonzero(hard & np.isfinite(theta_dot_mid)):
        roots = step_angle_roots(float(td[i]), float(target[i]), float(sl[i]), p)
        if roots:
            ref_i = float(phi_ref[i])
            phi[i] = min(roots, key=lambda r: abs(r - ref_i))
            sat[i] = False
        else:
            sat[i] = True
    return phi, sat


def _gap_array(td: np.ndarray, phi: np.ndarray, slope: np.ndarray, target_sq: np.ndarray):
    """``_gap``'s first part for arrays."""
    c0 = np.cos(slope)
    a2 = td * td + 2.0 * (c0 - np.cos(0.5 * phi - slope))
    return a2 * np.cos(phi) ** 2 - 2.0 * (c0 - np.cos(0.5 * phi + slope)) - target_sq


def _gap_and_slope_array(td: np.ndarray, phi: np.ndarray, slope: np.ndarray, target_sq):
    """``_gap`` and its derivative in phi for arrays: gap' = A' C + A C' + B' with
    A' = sin(phi/2 - slope), C' = -sin(2 phi), B' = -sin(phi/2 + slope) (see
    ``gap_curvature_bound`` for A, B, C)."""
    c0 = np.cos(slope)
    a2 = td * td + 2.0 * (c0 - np.cos(0.5 * phi - slope))
    c2 = np.cos(phi) ** 2
    gap = a2 * c2 - 2.0 * (c0 - np.cos(0.5 * phi + slope)) - target_sq
    dgap = np.sin(0.5 * phi - slope) * c2 - a2 * np.sin(2.0 * phi) - np.sin(0.5 * phi + slope)
    return gap, dgap
