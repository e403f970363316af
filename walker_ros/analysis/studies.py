"""The computations behind the paper's figures and the analyses it left out (``make paper``).

Each function computes one thing from the core and returns plain arrays or dataclasses; the
figures (``walker_ros.analysis.paper``) only draw them.

- ``steady_step_angles`` - phi = F2(theta', gamma): the step angles of eq. 16 that repeat a
  mid-stance velocity (Fig. 7); ``eq21_refit`` - a least-squares refit of eq. 21 (Fig. 8);
- ``mid_stance_map_jacobian`` - the Floquet multipliers of the integrated closed loop (the
  simulator, swing controller and DCLF law of ``run_scenario``) on the mid-stance section
  (theta', phi, phi'), by central differences;
- ``passive_walk`` - the passive walker from mid-stance to mid-stance with a push at each
  mid-stance (eq. 4 integrated by the compiled kernel, eq. 6-8 at the strike), for the basins
  and the Monte Carlo of random pushes; ``random_push_first_passage`` - steps to fall;
- ``steady_push_off_gait`` - the push-off gait that repeats itself (eq. 16-18) and its cost of
  transport and speed (eq. 17).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from walker_ros.core.control.dclf import LAMBDA, DclfParams
from walker_ros.core.dynamics import guards
from walker_ros.core.dynamics.energy import push_off_work
from walker_ros.core.dynamics.guards import watch
from walker_ros.core.dynamics.impact import heel_strike, hip_impulse
from walker_ros.core.dynamics.integrator import integrate
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.core.gait.poincare import PASSIVE_SUBSTEP, passive_gait
from walker_ros.core.gait.step_map import (
    next_theta_dot_mid_array,
    push_off_for,
    step_length,
    time_mid_to_strike,
    time_strike_to_mid,
)
from walker_ros.core.sim import batch


# -- Fig. 7 and 8 --------------------------------------------------------------------------------
def steady_step_angles(
    theta_dot: np.ndarray, slope: np.ndarray, phi_min: float = -1.0, phi_max: float = -0.02,
    n: int = 2000,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """phi = F2(theta', gamma): the step angles phi_k- < 0 at which eq. 16 (no push-off) gives
    theta'_{k+1} = theta'_k, on a grid of ``theta_dot`` x ``slope``.

    Returns (short, long): the root with the smallest |phi| and the one with the largest (nan where
    there is none; equal where there is one). The passive gaits lie on the short-step branch."""
    td = np.asarray(theta_dot, dtype=float)
    g = np.asarray(slope, dtype=float)
    phis = np.linspace(phi_max, phi_min, n)  # from short to long steps
    f = next_theta_dot_mid_array(td[..., None], phis, 0.0, g[..., None]) - td[..., None]
    s0, s1 = f[..., :-1], f[..., 1:]
    sign = (s0 * s1 <= 0) & np.isfinite(s0) & np.isfinite(s1)
    # linear interpolation inside the bracket (grid 5e-4 rad: error ~1e-7 rad, far below a pixel)
    w = np.where(sign, s0 / np.where(s0 - s1 == 0, 1.0, s0 - s1), np.nan)
    roots = np.where(sign, phis[:-1] + w * (phis[1:] - phis[:-1]), np.nan)
    has = sign.any(axis=-1)
    first = np.argmax(sign, axis=-1)
    last = sign.shape[-1] - 1 - np.argmax(sign[..., ::-1], axis=-1)
    short = np.where(has, np.take_along_axis(roots, first[..., None], -1)[..., 0], np.nan)
    long_ = np.where(has, np.take_along_axis(roots, last[..., None], -1)[..., 0], np.nan)
    return short, long_


def eq21_refit(abs_phi: np.ndarray, theta_dot_mid: np.ndarray) -> tuple[float, float, float]:
    """Least-squares fit theta'_mid = -(a |phi| + b) (the form of eq. 21); returns (a, b, the
    largest |residual|)."""
    x = np.asarray(abs_phi, dtype=float)
    y = -np.asarray(theta_dot_mid, dtype=float)
    a, b = np.polyfit(x, y, 1)
    return float(a), float(b), float(np.max(np.abs(a * x + b - y)))


# -- Floquet multipliers of the integrated closed loop -------------------------------------------
@dataclass(frozen=True)
class MapJacobian:
    state: np.ndarray  # fixed point (theta', phi, phi') at mid-stance
    jacobian: np.ndarray  # 3 x 3, d x_{k+1} / d x_k
    multipliers: np.ndarray  # eigenvalues, largest modulus first
    fixed_point_residual: float  # |x_{k+1} - x_k| at the fixed point


def mid_stance_map(
    x: np.ndarray, slope: float, lambda_: float, passive: bool, swing_planner: str = "cubic"
) -> np.ndarray:
    """One step of the integrated loop (``run_scenario``: simulator at 200 Hz ticks, swing
    controller with ``swing_planner`` - the paper's cubic unless told, DCLF law with the passive
    gait of ``slope`` as reference) from the mid-stance state x = (theta', phi, phi') to the next
    mid-stance."""
    from walker_ros.core.sim.closed_loop import run_scenario
    from walker_ros.core.sim.scenario import parse_scenario

    scn = parse_scenario(
        {"name": "map", "steps": 1, "slope": slope, "lambda": lambda_, "reference": "exact",
         "control": "passive" if passive else "dclf", "swing_planner": swing_planner}
    )  # fmt: skip
    seen: list[WalkerState] = []
    res = run_scenario(
        scn, start=(float(x[0]), float(x[1]), float(x[2])), on_mid_stance=seen.append
    )
    if res.fell or len(seen) < 2:
        raise RuntimeError(f"the walker fell from {x} ({res.fall_reason})")
    s = seen[1].state
    return np.array([s.theta_dot, s.phi, s.phi_dot])


def mid_stance_map_jacobian(
    slope: float,
    lambda_: float,
    passive: bool = False,
    eps: float = 1e-6,
    settle: int = 6,
    swing_planner: str = "cubic",
) -> MapJacobian:
    """Floquet multipliers of the walker on the mid-stance section (theta = 0): the fixed point is
    reached by walking ``settle`` steps from the passive gait's mid-stance state (for the passive
    walker the passive gait itself), then the 3 x 3 Jacobian by central differences. The swing
    planner is the paper's cubic (the figure's walker) unless ``swing_planner`` says."""
    g = passive_gait(slope)
    x = np.array([g.theta_dot_mid, g.phi_mid, g.phi_dot_mid])
    if not passive:
        for _ in range(settle):
            x = mid_stance_map(x, slope, lambda_, passive, swing_planner)
    jac = np.empty((3, 3))
    for j in range(3):
        dx = np.zeros(3)
        dx[j] = eps
        jac[:, j] = (
            mid_stance_map(x + dx, slope, lambda_, passive, swing_planner)
            - mid_stance_map(x - dx, slope, lambda_, passive, swing_planner)
        ) / (2 * eps)
    eig = np.linalg.eigvals(jac)
    eig = eig[np.argsort(-np.abs(eig))]
    res = float(np.max(np.abs(mid_stance_map(x, slope, lambda_, passive, swing_planner) - x)))
    return MapJacobian(x, jac, eig, res)


# -- the passive walker pushed at every mid-stance -------------------------------------------------
_TO_STRIKE = (
    watch("strike", guards.SWING_FOOT_CONTACT),
    watch("back", guards.FELL_BACKWARD),
    watch("down", guards.HIP_DOWN),
    watch("flight", guards.FLIGHT),
)
_TO_MID = (
    watch("mid", guards.MID_STANCE),
    watch("back", guards.FELL_BACKWARD),
    watch("flight", guards.FLIGHT),
)


def _admissible(s: WalkerState, slope: float) -> bool:
    return s.theta_dot < 0.0 and s.theta_dot**2 < math.cos(s.theta - slope)


def passive_walk(
    slope: float, impulses: np.ndarray, start: WalkerState | None = None
) -> tuple[int, list[float]]:
    """The passive walker from the passive gait's mid-stance (or ``start``), a hip impulse
    ``impulses[k]`` at mid-stance k (as the simulator's ``hip_impulse``), for len(impulses) steps.

    Returns (step it fell at or -1, theta' at each mid-stance reached, after its push)."""
    if start is None:
        g = passive_gait(slope)
        start = WalkerState(0.0, g.theta_dot_mid, g.phi_mid, g.phi_dot_mid)
    s = start
    seen: list[float] = []
    for k, j in enumerate(impulses):
        if j:
            s = hip_impulse(s, float(j), slope)
        seen.append(s.theta_dot)
        if not _admissible(s, slope):
            return k, seen
        seg = integrate(s, 50.0, slope, 0.0, _TO_STRIKE, PASSIVE_SUBSTEP)
        if seg.event != "strike":
            return k, seen
        s = heel_strike(seg.state, 0.0)
        seg = integrate(s, 50.0, slope, 0.0, _TO_MID, PASSIVE_SUBSTEP)
        if seg.event != "mid":
            return k, seen
        s = WalkerState(0.0, seg.state.theta_dot, seg.state.phi, seg.state.phi_dot)
    return -1, seen


def basin_rows(
    slopes, impulses_passive, impulses_dclf, steps: int, lambda_: float
) -> list[tuple[float, float, str, bool]]:
    """(slope, impulse, walker, survives ``steps`` steps) for a push at mid-stance 0: the passive
    walker integrated (``passive_walk``), the DCLF walker on the batch map."""
    rows: list[tuple[float, float, str, bool]] = []
    p = DclfParams(lambda_=lambda_)
    for s in slopes:
        g = passive_gait(float(s))
        for j in impulses_passive:
            kicks = np.zeros(steps)
            kicks[0] = j
            rows.append((float(s), float(j), "passive", passive_walk(float(s), kicks)[0] < 0))
        imp = np.asarray(impulses_dclf, dtype=float)
        n = imp.size
        res = batch.walk_downhill(
            np.full(n, g.theta_dot_mid), np.full(n, g.theta_dot_mid), np.full(n, g.phi_strike),
            float(s), np.full(n, lambda_), steps, imp, p,
        )  # fmt: skip
        rows += [(float(s), float(j), "dclf", bool(f < 0)) for j, f in zip(imp, res.fell_at)]  # noqa: B905
    return rows


def basin_edges(rows, walker: str) -> dict[float, tuple[float, float]]:
    """Per slope, the contiguous interval of surviving impulses around 0 (grid values)."""
    out: dict[float, tuple[float, float]] = {}
    for s in sorted({r[0] for r in rows}):
        ok = sorted((r[1], r[3]) for r in rows if r[0] == s and r[2] == walker)
        z = min(range(len(ok)), key=lambda i: abs(ok[i][0]))
        if not ok[z][1]:
            out[s] = (math.nan, math.nan)
            continue
        lo = hi = z
        while lo > 0 and ok[lo - 1][1]:
            lo -= 1
        while hi < len(ok) - 1 and ok[hi + 1][1]:
            hi += 1
        out[s] = (ok[lo][0], ok[hi][0])
    return out


@dataclass(frozen=True)
class FirstPassage:
    sigma: float
    walkers: int
    max_steps: int
    steps_walked: np.ndarray  # per walker (= max_steps if it never fell)
    falls: int

    @property
    def mean_first_passage(self) -> float:
        """Mean steps to fall, maximum-likelihood for a constant fall rate with censoring:
        steps walked by all walkers / number of falls (inf if none fell)."""
        return float(self.steps_walked.sum() / self.falls) if self.falls else math.inf

    @property
    def ci95(self) -> tuple[float, float]:
        """Approximate 95 % interval of the mean first-passage time (falls ~ Poisson)."""
        if not self.falls:
            return (float(self.steps_walked.sum()) / 3.0, math.inf)  # 'rule of three'
        m, f = self.mean_first_passage, self.falls
        return (m / (1 + 1.96 / math.sqrt(f)), m / max(1 - 1.96 / math.sqrt(f), 1e-9))


def random_push_first_passage(
    walker: str, slope: float, sigma: float, walkers: int, max_steps: int, seed: int,
    lambda_: float = LAMBDA.default,
) -> FirstPassage:  # fmt: skip
    """Steps until the walker falls when every mid-stance gets an independent hip impulse
    J_k ~ N(0, sigma^2): the DCLF walker on the batch map (reference: the passive gait), the
    passive walker integrated (``passive_walk``). The same seed gives both walkers the same
    pushes."""
    rng = np.random.default_rng(seed)
    kicks = rng.normal(0.0, sigma, size=(walkers, max_steps))
    if walker == "dclf":
        g = passive_gait(slope)
        res = batch.walk_downhill(
            np.full(walkers, g.theta_dot_mid), np.full(walkers, g.theta_dot_mid),
            np.full(walkers, g.phi_strike), slope, np.full(walkers, lambda_), max_steps,
            params=DclfParams(lambda_=lambda_), impulses=kicks,
        )  # fmt: skip
        fell = res.fell_at
    else:
        fell = np.array([passive_walk(slope, kicks[i])[0] for i in range(walkers)])
    walked = np.where(fell >= 0, fell, max_steps)
    return FirstPassage(sigma, walkers, max_steps, walked, int(np.sum(fell >= 0)))


def first_passage_task(args: tuple) -> FirstPassage:
    """``random_push_first_passage(*args)``: one task of a process pool (``sweep.run_chunks``)."""
    return random_push_first_passage(*args)


# -- cost of transport ---------------------------------------------------------------------------
@dataclass(frozen=True)
class SteadyGait:
    slope: float
    theta_dot_mid: float
    phi_strike: float
    push_off: float
    step_time: float
    step_length: float

    @property
    def speed(self) -> float:
        """Mean forward speed, step length / step time (sqrt(g l))."""
        return self.step_length / self.step_time

    @property
    def cost_of_transport(self) -> float:
        """Push-off work per weight and distance (P^2 / 2 / step length)."""
        return push_off_work(self.push_off) / self.step_length


def steady_push_off_gait(theta_dot_mid: float, phi_strike: float, slope: float) -> SteadyGait:
    """The gait that repeats ``theta_dot_mid`` with step angle ``phi_strike`` on ``slope`` using
    the push-off of eq. 18; step time from eq. 17 (mid-stance to strike, strike to mid-stance)."""
    p = push_off_for(theta_dot_mid, phi_strike, theta_dot_mid, slope)
    t = time_mid_to_strike(theta_dot_mid, phi_strike, slope) + time_strike_to_mid(
        theta_dot_mid, phi_strike, slope
    )
    return SteadyGait(slope, theta_dot_mid, phi_strike, p, t, step_length(phi_strike))


# -- the basin of attraction in the strike section ------------------------------------------------
@dataclass(frozen=True)
class StateBasin:
    """Which starts just after a heel strike, (theta, theta') with the swing leg as the strike
    leaves it (phi = 2 theta, phi' = (1 - cos 2 theta) theta', eq. 6-8), walk ``steps`` steps and
    end within ``tol`` of the gait: ``passive[i, j]`` and ``dclf[i, j]`` for ``theta[i]``,
    ``theta_dot[j]``; ``fixed_point`` the passive gait's (theta, theta') after the strike."""

    slope_rad: float
    theta: np.ndarray
    theta_dot: np.ndarray
    passive: np.ndarray
    dclf: np.ndarray
    fixed_point: tuple[float, float]
    steps: int


def _passive_converges(theta: float, theta_dot: float, slope: float, steps: int, fp, tol: float):
    from walker_ros.core.gait.poincare import NoGait
    from walker_ros.core.gait.stride import stride_map

    if theta_dot >= 0.0 or theta_dot**2 >= math.cos(theta - slope):
        return False
    try:
        x = stride_map(np.array([theta, theta_dot]), slope, steps)
    except NoGait:
        return False
    return bool(abs(x[0] - fp[0]) < tol and abs(x[1] - fp[1]) < tol)


def state_basin(
    slope: float,
    theta: np.ndarray,
    theta_dot: np.ndarray,
    lambda_: float = LAMBDA.default,
    steps: int = 20,
    tol: float = 1e-3,
) -> StateBasin:
    """The basin of attraction of the passive gait and of the DCLF walker (reference: the passive
    gait's mid-stance velocity and step angle, rate ``lambda_``) in the strike section.

    Passive: the strike-to-strike map integrated (``stride_map``, eq. 4 and 6-8) ``steps`` times,
    in the basin if it neither falls nor ends farther than ``tol`` from the fixed point. DCLF: the
    first half step is passive and reaches mid-stance with theta'_0 = -sqrt(theta'^2 + 2 (cos(theta
    - slope) - cos(slope))) (stance energy is conserved; no root: it falls back), from there the
    batch map of the closed loop (eq. 16, the DCLF law) for ``steps`` steps, in the basin if it
    does not fall and ends within the paper's 0.005 of the reference."""
    g = passive_gait(slope)
    fp = (g.theta, g.theta_dot)
    th = np.asarray(theta, dtype=float)
    thd = np.asarray(theta_dot, dtype=float)
    passive = np.array(
        [[_passive_converges(float(a), float(b), slope, steps, fp, tol) for b in thd] for a in th]
    )
    A, B = np.meshgrid(th, thd, indexing="ij")
    ok = (B < 0.0) & (B**2 < np.cos(A - slope))  # eq. 9 at the start
    rad = B**2 + 2.0 * (np.cos(A - slope) - math.cos(slope))
    ok &= rad > 0.0
    td0 = -np.sqrt(np.where(ok, rad, 1.0))
    n = td0.size
    res = batch.walk_downhill(
        td0.ravel(), np.full(n, g.theta_dot_mid), np.full(n, g.phi_strike), slope,
        np.full(n, lambda_), steps,
    )  # fmt: skip
    last = res.theta_dot_mid[:, -1]
    dclf = ok.ravel() & (res.fell_at < 0) & (np.abs(last - g.theta_dot_mid) < 0.005)
    return StateBasin(slope, th, thd, passive, dclf.reshape(A.shape), fp, steps)
