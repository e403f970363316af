"""Passive gaits of the simplest walker over slope: the fixed points of the stride map
(``stride.py``), continued in slope, with their stability and the period-doubling cascade.

Branches (``continuation.py``: pseudo-arclength in (theta*, theta'*, slope)):

- ``long`` and ``short``, the two period-one gaits, continued in both directions from Garcia et
  al.'s (1998) fixed points at slope 0.009 (their branch identity is defined there and carried by
  continuation, never by a Newton guess) down to ``SLOPE_MIN_RAD`` (both tend to theta* = 0 as
  slope^(1/3)) and up to where they cease to be gaits. Neither folds: both reach the edge of the
  admissible stance region (eq. 9), where the stance foot would leave the ground just before the
  strike (slope about 0.26, ``walker_gait bifurcation`` prints the numbers);
- ``period2``, ``period4``, ``period8``: fixed points of the 2-, 4-, 8-stride maps, each born at a
  flip (an eigenvalue through -1) of the branch before it and followed from there by branch
  switching along the critical eigenvector.

Each branch is extended on demand and kept for the process (it never changes), so the
supervisor's look-ups at each slope change cost one Newton refinement (a few strides) from the
interpolated branch point. A look-up is checked to stay on its branch; where a branch does not
exist the error says where it does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache, lru_cache
from itertools import pairwise

import numpy as np

from walker_ros.core.gait import branch_cache
from walker_ros.core.gait.continuation import (
    Continuation,
    ContinuationError,
    Event,
    Point,
    Settings,
    flip_test,
    switch_at_flip,
)
from walker_ros.core.gait.stride import (
    PASSIVE_SUBSTEP,
    NoGait,
    passive_step,
    post_strike_state,
    stride_jacobian,
    stride_map,
    stride_margins,
)

__all__ = [
    "PASSIVE_SUBSTEP",
    "NoGait",
    "PassiveGait",
    "PeriodicGait",
    "branch_data",
    "branch_summary",
    "first_flip",
    "gait_table",
    "passive_gait",
    "periodic_gait",
    "prepare",
]

#: Garcia et al. (1998), slope 0.009: the fixed points that name the two period-one branches.
ANCHOR_SLOPE_RAD = 0.009
GARCIA_1998 = {
    "long": (0.20031090049483, -0.19983247291764),
    "short": (0.19393736960624, -0.20386692731962),
}
#: Lowest slope the period-one branches are continued to (they tend to theta* = 0 at slope 0).
SLOPE_MIN_RAD = 1e-5
PERIOD_ONE = ("long", "short")
#: Period-doubled branches, each born at a flip of its parent.
DOUBLED = {"period2": ("long", 2), "period4": ("period2", 4), "period8": ("period4", 8)}
#: The period-4 and -8 branches are followed over the cascade only, up to this slope (beyond,
#: their multipliers pass 10^3 and the finite-difference Jacobians of the 4- and 8-stride maps
#: lose the accuracy the corrector needs); the period-one and -2 branches go to their ends.
SLOPE_CAP_RAD = {"period4": 0.02, "period8": 0.02}
GAITS = (*PERIOD_ONE, *DOUBLED)
#: Newton refinement of a look-up: converged when the step is below this.
_REFINE_TOL = 1e-13
#: A refined look-up may move this far from the interpolated branch point, no further.
_ON_BRANCH_TOL = 1e-5
_END_TOL_RAD = 1e-12
#: Branches are extended in chunks that end at multiples of this slope going up, and at these
#: slopes going down (see ``_Sweep._next_stop``).
_CHUNK_UP_RAD = 0.01
_CHUNKS_DOWN_RAD = (0.005, 0.002, 0.001, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, SLOPE_MIN_RAD)
_SETTINGS = Settings(h0=1e-3, h_max=5e-3, tol=1e-12, max_newton=20)


@dataclass(frozen=True)
class PassiveGait:
    """A period-one passive gait (state just after heel strike) and its stability."""

    slope_rad: float
    gait: str  # "long" or "short": the continued branch it lies on
    theta: float
    theta_dot: float
    phi: float
    phi_dot: float
    step_time: float
    eigenvalues: tuple[complex, ...]
    theta_dot_mid: float  # stance velocity at mid-stance
    phi_mid: float  # swing state at mid-stance
    phi_dot_mid: float
    time_to_mid_stance: float

    @property
    def stable(self) -> bool:
        return max(abs(e) for e in self.eigenvalues) < 1.0

    @property
    def phi_strike(self) -> float:
        """Inter-leg angle just before the strike (< 0): the step angle phi_k-."""
        return -self.phi

    @property
    def step_length(self) -> float:
        return 2.0 * math.sin(self.theta)


@dataclass(frozen=True)
class PeriodicGait:
    """A period-n passive gait: its n strides (states just after each strike, starting with the
    longest step) and the eigenvalues of the n-stride map."""

    slope_rad: float
    gait: str  # "period2", "period4", "period8"
    period: int
    theta: tuple[float, ...]
    theta_dot: tuple[float, ...]
    step_time: tuple[float, ...]
    theta_dot_mid: tuple[float, ...]
    eigenvalues: tuple[complex, ...]

    @property
    def stable(self) -> bool:
        return max(abs(e) for e in self.eigenvalues) < 1.0

    @property
    def phi_strike(self) -> tuple[float, ...]:
        return tuple(-2.0 * t for t in self.theta)


# -- the continued branches -------------------------------------------------------------------


def _residual(strides: int):
    """G(theta, theta', slope) = F^n(x) - x, on the smooth map (followed through eq. 9's edge, so
    that the edge can be located on both sides; look-ups use the admissible map)."""

    def g(u: np.ndarray) -> np.ndarray:
        return stride_map(u[:2], float(u[2]), strides, admissible=False) - u[:2]

    return g


def orbit_margin(theta: float, theta_dot: float, slope_rad: float, strides: int) -> float:
    """Least margin (eq. 9) over the strides of the orbit through (theta, theta'): > 0 where it is
    a gait, < 0 where the walker would fall back or its stance foot leave the ground."""
    least = math.inf
    th, thd = theta, theta_dot
    for _ in range(strides):
        start = post_strike_state(th, thd)
        step = passive_step(start, slope_rad, admissible=False)
        least = min(least, *stride_margins(step, start, slope_rad))
        th, thd = step.after_strike.theta, step.after_strike.theta_dot
    return least


def _stability_test(u: np.ndarray, jac: np.ndarray, t: np.ndarray) -> float:
    """1 - max |eigenvalue| of the n-stride map (A = dG/dx + I)."""
    return 1.0 - float(np.max(np.abs(np.linalg.eigvals(jac[:, :2] + np.eye(2)))))


def _continuation(strides: int, lo: float, hi: float) -> Continuation:
    def margin(u: np.ndarray, jac: np.ndarray, t: np.ndarray) -> float:
        return orbit_margin(float(u[0]), float(u[1]), float(u[2]), strides)

    return Continuation(
        _residual(strides),
        _SETTINGS,
        tests={"flip": flip_test(2), "stability": _stability_test},
        stops={
            "admissible": margin,
            "slope_min": lambda u, j, t: float(u[2]) - lo,
            "slope_max": lambda u, j, t: hi - float(u[2]),
        },
        failures=(NoGait,),
        stop_at_fold=True,
    )


_END_REASONS = {
    "admissible": "the stance foot would leave the ground before the strike (eq. 9)",
    "slope_min": "lowest slope continued",
    "slope_cap": "continued no further (the cascade is over)",
    "fold": "a fold: the branch turns back in slope",
}


@dataclass(frozen=True)
class BranchEvent:
    """A point where something happens on a branch: ``flip`` (an eigenvalue through -1: period
    doubling), ``stability`` (max |eigenvalue| through 1, with ``eigenvalues`` saying how),
    ``start``/``end``."""

    gait: str
    kind: str
    slope_rad: float
    theta: float
    theta_dot: float
    eigenvalues: tuple[complex, ...]
    note: str = ""


class _Sweep:
    """One direction of a branch from its first point, extended on demand."""

    def __init__(self, strides: int, first: Point, direction: int, cap: float = math.inf) -> None:
        self.strides = strides
        self.direction = direction  # +1: towards larger slopes
        self.cap = cap  # continued no further up than this
        self.points: list[Point] = [first]
        self.events: list[Event] = []
        self.end: str = ""  # why the branch ends this way ("" while it may go on)

    @property
    def reach(self) -> float:
        return float(self.points[-1].u[2])

    def _next_stop(self) -> float:
        """The next chunk boundary beyond the reach: every process extends a branch through the
        same boundaries, so its points, and every look-up, are the same bit for bit whatever
        was asked first."""
        if self.direction > 0:
            k = math.floor(self.reach / _CHUNK_UP_RAD + 1e-9) + 1
            return min(k * _CHUNK_UP_RAD, self.cap)
        return max((c for c in _CHUNKS_DOWN_RAD if c < self.reach * (1 - 1e-9)), default=0.0)

    def extend(self, slope_rad: float) -> None:
        """Continue, chunk by chunk, until the branch passes ``slope_rad`` or ends."""
        while not self.end and self.direction * (slope_rad - self.reach) >= 0.0:
            stop = self._next_stop()
            if self.direction > 0:
                lo, hi = SLOPE_MIN_RAD, stop
            else:
                lo, hi = max(stop, SLOPE_MIN_RAD), self.cap
            run = _continuation(self.strides, lo, hi).run(self.points[-1])
            self.points.extend(run.points[1:])
            self.events.extend(e for e in run.events if e.kind not in ("slope_max", "slope_min"))
            if run.stop_reason == "slope_max" and self.direction > 0:
                if hi >= self.cap:
                    self.end = "slope_cap"
                continue
            if run.stop_reason == "slope_min" and self.direction < 0 and lo > SLOPE_MIN_RAD:
                continue
            self.end = run.stop_reason or "stopped"


class _Branch:
    """A continued branch: a downward and an upward sweep from its first point (period one), or
    one sweep away from the flip it is born at (period doubled)."""

    def __init__(self, gait: str, sweeps: list[_Sweep] | None = None) -> None:
        self.gait = gait
        self.sweeps: list[_Sweep] = []
        self.born: Point | None = None  # the flip point of the parent (period doubled)
        self.read_back_whole = False  # read from the cache complete (``_stored_complete``)
        if sweeps is not None:  # read back (``branch_cache``): nothing to compute
            self.sweeps = sweeps
            self.strides = sweeps[0].strides
        elif gait in PERIOD_ONE:
            self.strides = 1
            cont = _continuation(1, SLOPE_MIN_RAD, math.inf)
            theta, theta_dot = GARCIA_1998[gait]
            u0 = np.array([theta, theta_dot, ANCHOR_SLOPE_RAD])
            for d in (-1, +1):
                first = cont.start(u0, np.array([0.0, 0.0, float(d)]))
                self.sweeps.append(_Sweep(1, first, d))
        else:
            parent_name, self.strides = DOUBLED[gait]
            parent = _branch(parent_name)
            flip = parent.flip_point()
            if flip is None:
                raise NoGait(f"the {parent_name} branch has no flip: no {gait} gait")
            self.born = flip
            first = _switch(self.strides, flip)
            # supercritical (the doubled orbit exists beyond the flip) or subcritical
            direction = 1 if first.u[2] >= flip.u[2] else -1
            cap = SLOPE_CAP_RAD.get(gait, math.inf)
            self.sweeps.append(_Sweep(self.strides, first, direction, cap))

    def flip_point(self) -> Point | None:
        """The first flip (towards larger slopes) on the branch, continuing up until one is found
        or the branch ends."""
        up = self.sweeps[-1]
        while True:
            flips = [e.point for e in up.events if e.kind == "flip"]
            if flips:
                return flips[0]
            if up.end:
                return None
            up.extend(up.reach)

    def covers(self, slope_rad: float) -> None:
        for sw in self.sweeps:
            if sw.direction * (slope_rad - float(sw.points[0].u[2])) >= 0.0:
                sw.extend(slope_rad)

    def points(self) -> list[Point]:
        """Every point, in increasing slope."""
        out: list[Point] = []
        for sw in self.sweeps:
            pts = sw.points if sw.direction > 0 else sw.points[::-1]
            if out and pts and np.allclose(out[-1].u, pts[0].u):
                pts = pts[1:]
            out.extend(pts)
        return out

    def range(self) -> tuple[float, float]:
        pts = self.points()
        return float(pts[0].u[2]), float(pts[-1].u[2])

    def complete(self) -> None:
        for sw in self.sweeps:
            while not sw.end:
                sw.extend(sw.reach + sw.direction * 0.02)


def _switch(strides: int, flip: Point) -> Point:
    """First point of the period-``strides`` branch at the flip of the period-``strides // 2``
    branch: the smallest amplitude along the critical eigenvector that converges and is not the
    parent orbit (|F^(n/2)(x) - x| is about 2 x amplitude there)."""
    cont = _continuation(strides, SLOPE_MIN_RAD, math.inf)
    parent = _residual(strides // 2)
    for amplitude in (2e-4, 1e-4, 5e-5, 2.5e-5):
        try:
            pt, _ = switch_at_flip(cont, flip, amplitude)
        except (ContinuationError, NoGait, np.linalg.LinAlgError):
            continue
        split = float(np.linalg.norm(parent(pt.u))) / (2.0 * amplitude)
        if 0.5 < split < 1.5:
            return pt
    raise NoGait(f"no period-{strides} branch could be started at the flip")


#: the branches this process has continued (each is extended on demand and never changes)
_BRANCHES: dict[str, _Branch] = {}


def _branch(gait: str) -> _Branch:
    if gait not in GAITS:
        raise ValueError(f"gait must be one of {GAITS}, got {gait!r}")
    b = _BRANCHES.get(gait)
    if b is None:  # a complete branch stored by an earlier process, else one begun here
        b = _stored_complete(gait)
        b = _BRANCHES[gait] = b if b is not None else _Branch(gait)
    return b


def _points_arrays(prefix: str, points: list[Point]) -> dict[str, np.ndarray]:
    return {
        f"{prefix}u": np.array([p.u for p in points], dtype=float),
        f"{prefix}jac": np.array([p.jac for p in points], dtype=float),
        f"{prefix}tangent": np.array([p.tangent for p in points], dtype=float),
    }


def _branch_arrays(b: _Branch) -> dict[str, np.ndarray]:
    """A branch as arrays for ``branch_cache``: its sweeps' points and events, and for a doubled
    branch the flip point it is born at."""
    out: dict[str, np.ndarray] = {"sweeps": np.array(len(b.sweeps))}
    if b.born is not None:
        out.update(_points_arrays("born_", [b.born]))
    for i, sw in enumerate(b.sweeps):
        pre = f"s{i}_"
        out[f"{pre}meta"] = np.array([sw.strides, sw.direction, sw.cap], dtype=float)
        out[f"{pre}end"] = np.array(sw.end)
        out.update(_points_arrays(pre, sw.points))
        out[f"{pre}ev_kind"] = np.array([e.kind for e in sw.events], dtype=str)
        out[f"{pre}ev_index"] = np.array([e.index for e in sw.events], dtype=np.int64)
        out.update(_points_arrays(f"{pre}ev_", [e.point for e in sw.events]))
    return out


def _points_from(a: dict[str, np.ndarray], prefix: str, n: int) -> list[Point]:
    u, jac, tan = (a[f"{prefix}{k}"] for k in ("u", "jac", "tangent"))
    if n and not (u.shape == (n, 3) and tan.shape == (n, 3) and jac.shape == (n, 2, 3)):
        raise ValueError("branch cache: points of the wrong shape")
    if n and not (np.isfinite(u).all() and np.isfinite(tan).all() and np.isfinite(jac).all()):
        raise ValueError("branch cache: points that are not finite")
    return [Point(u[i].copy(), jac[i].copy(), tan[i].copy()) for i in range(n)]


def _branch_from_arrays(gait: str, a: dict[str, np.ndarray]) -> _Branch:
    """The inverse of ``_branch_arrays``; ``ValueError`` (or ``KeyError``) if the arrays are not
    a ``gait`` branch's (a period-one branch: two sweeps of one stride; a doubled one: one sweep
    of its strides and the flip it is born at)."""
    doubled = gait not in PERIOD_ONE
    strides_expected = DOUBLED[gait][1] if doubled else 1
    sweeps = []
    for i in range(int(a["sweeps"])):
        pre = f"s{i}_"
        strides, direction, cap = (float(v) for v in a[f"{pre}meta"])
        sw = _Sweep(int(strides), Point(*(np.zeros(1),) * 3), int(direction), cap)
        sw.points = _points_from(a, pre, len(a[f"{pre}u"]))
        kinds, index = a[f"{pre}ev_kind"], a[f"{pre}ev_index"]
        pts = _points_from(a, f"{pre}ev_", len(kinds))
        if (
            not sw.points
            or len(index) != len(kinds)
            or strides != strides_expected
            or direction not in (-1, 1)
        ):
            raise ValueError(f"branch cache: not a {gait} branch")
        if len(index) and not (0 <= index.min() and index.max() < len(sw.points)):
            raise ValueError("branch cache: an event index outside its sweep")
        sw.events = [Event(str(k), p, int(j)) for k, p, j in zip(kinds, pts, index, strict=True)]
        sw.end = str(a[f"{pre}end"])
        sweeps.append(sw)
    if len(sweeps) != (1 if doubled else 2):
        raise ValueError("branch cache: a period-one branch has two sweeps, a doubled one one")
    b = _Branch(gait, sweeps)
    if doubled:
        (b.born,) = _points_from(a, "born_", 1)
    elif "born_u" in a:
        raise ValueError("branch cache: a period-one branch is born at no flip")
    return b


def _hermite(a: Point, b: Point, slope_rad: float) -> np.ndarray:
    """The branch between two consecutive points at ``slope_rad``: the cubic Hermite curve in
    arclength through both with their unit tangents (accurate where x(slope) is steep, as near
    slope 0 where theta* ~ slope^(1/3)), at the parameter where its slope component equals
    ``slope_rad`` (bisection: the branches here are monotonic in slope)."""
    chord = b.u - a.u
    ds = float(np.linalg.norm(chord))
    ta = a.tangent if float(a.tangent @ chord) >= 0.0 else -a.tangent  # the sweeps run both ways
    tb = b.tangent if float(b.tangent @ chord) >= 0.0 else -b.tangent

    def curve(s: float) -> np.ndarray:
        h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
        h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
        return h00 * a.u + h10 * ds * ta + h01 * b.u + h11 * ds * tb

    lo, hi = 0.0, 1.0
    rising = b.u[2] >= a.u[2]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if (curve(mid)[2] < slope_rad) == rising:
            lo = mid
        else:
            hi = mid
    return curve(0.5 * (lo + hi))[:2]


def _where(gait: str) -> str:
    """Where the ``gait`` branch exists, and why it ends, for error messages."""
    b = _branch(gait)
    b.complete()
    lo, hi = b.range()
    parts = []
    if b.born is not None:
        parts.append(
            f"born at the flip of the {DOUBLED[gait][0]} gait at slope {b.born.u[2]:.6f}, "
            f"resolved from {lo:.6f}"
        )
    for sw in b.sweeps:
        if sw.end == "slope_min":
            parts.append(f"continued down to slope {sw.reach:g}; theta* -> 0 as slope -> 0")
        elif sw.end:
            side = "above" if sw.direction > 0 else "below"
            parts.append(f"ends {side} at slope {sw.reach:.6f}: {_END_REASONS.get(sw.end, sw.end)}")
    return f"the {gait} branch exists for {lo:.6g} <= slope <= {hi:.6g} ({'; '.join(parts)})"


def _on_branch(gait: str, slope_rad: float) -> np.ndarray:
    """The branch point at ``slope_rad``: interpolated, refined by Newton at that slope with the
    admissible map, and checked to be the same point."""
    b = _branch(gait)
    b.covers(slope_rad)
    pts = b.points()
    lo, hi = float(pts[0].u[2]), float(pts[-1].u[2])
    # the ends are located to about 1e-13 in slope: a look-up at the end itself is on the branch
    if not lo - _END_TOL_RAD <= slope_rad <= hi + _END_TOL_RAD:
        raise NoGait(f"no {gait} gait at slope {slope_rad:g}: {_where(gait)}")
    slopes = np.array([p.u[2] for p in pts])
    i = int(np.clip(np.searchsorted(slopes, slope_rad) - 1, 0, len(pts) - 2))
    guess = _hermite(pts[i], pts[i + 1], slope_rad)
    x = np.array(guess)
    n = b.strides
    try:
        for _ in range(20):
            r = stride_map(x, slope_rad, n) - x
            jac = stride_jacobian(x, slope_rad, n) - np.eye(2)
            dx = np.linalg.solve(jac, -r)
            x = x + dx
            if float(np.max(np.abs(dx))) < _REFINE_TOL:
                break
        else:
            raise NoGait(f"the {gait} gait at slope {slope_rad:g} did not refine")
    except NoGait as exc:
        raise NoGait(f"no {gait} gait at slope {slope_rad:g} ({exc}): {_where(gait)}") from exc
    if float(np.max(np.abs(x - guess))) > _ON_BRANCH_TOL:
        raise RuntimeError(
            f"the {gait} look-up at slope {slope_rad:g} left its branch "
            f"(moved {np.max(np.abs(x - guess)):.2e} from the continued point)"
        )
    return x


def _eigenvalues(x: np.ndarray, slope_rad: float, strides: int) -> tuple[complex, ...]:
    eig = np.linalg.eigvals(stride_jacobian(x, slope_rad, strides))
    return tuple(complex(e) for e in sorted(eig, key=lambda e: (-abs(e), -e.imag)))


@lru_cache(maxsize=1024)
def passive_gait(slope_rad: float, gait: str = "long") -> PassiveGait:
    """The period-one passive gait on the continued ``long`` or ``short`` branch at that slope
    (stable or not: see ``stable``); ``NoGait`` naming the branch's range where it does not
    exist. Cached: the gait at a slope never changes."""
    if gait not in PERIOD_ONE:
        raise ValueError(f"gait must be one of {PERIOD_ONE}, got {gait!r}")
    if not slope_rad > 0.0:
        raise NoGait(f"passive gaits need a downhill slope (> 0), got {slope_rad:g}")
    x = _on_branch(gait, slope_rad)
    start = post_strike_state(float(x[0]), float(x[1]))
    step = passive_step(start, slope_rad)
    return PassiveGait(
        slope_rad=slope_rad,
        gait=gait,
        theta=float(x[0]),
        theta_dot=float(x[1]),
        phi=start.phi,
        phi_dot=start.phi_dot,
        step_time=step.step_time,
        eigenvalues=_eigenvalues(x, slope_rad, 1),
        theta_dot_mid=step.mid_stance.theta_dot,
        phi_mid=step.mid_stance.phi,
        phi_dot_mid=step.mid_stance.phi_dot,
        time_to_mid_stance=step.time_to_mid_stance,
    )


@lru_cache(maxsize=256)
def periodic_gait(slope_rad: float, gait: str = "period2") -> PeriodicGait:
    """The period-n gait on the continued ``period2``/``period4``/``period8`` branch."""
    if gait not in DOUBLED:
        raise ValueError(f"gait must be one of {tuple(DOUBLED)}, got {gait!r}")
    x = _on_branch(gait, slope_rad)
    n = _branch(gait).strides
    rows = []
    th, thd = float(x[0]), float(x[1])
    for _ in range(n):
        step = passive_step(post_strike_state(th, thd), slope_rad)
        rows.append((th, thd, step.step_time, step.mid_stance.theta_dot))
        th, thd = step.after_strike.theta, step.after_strike.theta_dot
    k = max(range(n), key=lambda i: rows[i][0])
    rows = rows[k:] + rows[:k]
    return PeriodicGait(
        slope_rad=slope_rad,
        gait=gait,
        period=n,
        theta=tuple(r[0] for r in rows),
        theta_dot=tuple(r[1] for r in rows),
        step_time=tuple(r[2] for r in rows),
        theta_dot_mid=tuple(r[3] for r in rows),
        eigenvalues=_eigenvalues(np.array(rows[0][:2]), slope_rad, n),
    )


# -- whole branches, for tables, the CLI and the bifurcation diagram ---------------------------


@dataclass(frozen=True)
class BranchData:
    """A whole continued branch: per point the slope, the n orbit points (theta*, theta'*) (shape
    (m, n)), the eigenvalues of the n-stride map (m, 2), and its events (``start``, ``end`` with
    the reason, ``flip``, ``stability``)."""

    gait: str
    period: int
    slope_rad: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    eigenvalues: np.ndarray
    events: tuple[BranchEvent, ...]

    @property
    def stable(self) -> np.ndarray:
        return np.max(np.abs(self.eigenvalues), axis=1) < 1.0


def _event(gait: str, kind: str, pt: Point, note: str = "", squared: bool = False) -> BranchEvent:
    """An event at a branch point; ``squared``: the eigenvalues of the map applied twice (a
    doubled branch at its birth, where its map is the parent's applied twice)."""
    a = pt.jac[:, :2] + np.eye(2)
    if squared:
        a = a @ a
    eig = tuple(complex(e) for e in sorted(np.linalg.eigvals(a), key=lambda e: -abs(e)))
    return BranchEvent(gait, kind, float(pt.u[2]), float(pt.u[0]), float(pt.u[1]), eig, note)


def _orbit(x: np.ndarray, slope_rad: float, n: int) -> np.ndarray:
    out = np.empty((n, 2))
    out[0] = x
    for k in range(1, n):
        out[k] = stride_map(out[k - 1], slope_rad, 1, admissible=False)
    return out


#: where this process's complete branches came from (``_branch``, ``_complete_branch``): "cache"
#: (read back whole) or "computed"; what is reported, not what decides (that is the branch's own
#: ``read_back_whole``: this record outlives a branch dropped from ``_BRANCHES``)
completed_from: dict[str, str] = {}


def _stored_complete(gait: str) -> _Branch | None:
    """The ``gait`` branch continued to both of its ends as an earlier process of the same code
    stored it (``branch_cache`` name ``<gait>-complete``), or None."""
    arrays = branch_cache.load(f"{gait}-complete")
    if arrays is None:
        return None
    try:
        b = _branch_from_arrays(gait, arrays)
    except (ValueError, KeyError, TypeError, IndexError):
        return None
    if not all(sw.end for sw in b.sweeps):
        return None
    b.read_back_whole = True
    completed_from[gait] = "cache"
    return b


def _complete_branch(gait: str) -> _Branch:
    """The ``gait`` branch continued to both of its ends; completed here (and stored for the next
    process) unless ``_branch`` read it back whole. Read back or computed, its points are the
    same bit for bit (the sweeps go through fixed chunk boundaries)."""
    b = _branch(gait)
    if b.read_back_whole:
        return b
    b.complete()  # (a branch may have reached its ends already, looking for its flip)
    completed_from[gait] = "computed"
    # stored whether or not a file is there: one that was (``_branch`` did not read it) was
    # damaged or of a branch begun here before it was written; either way this one is whole
    branch_cache.save(f"{gait}-complete", _branch_arrays(b))
    return b


@cache
def branch_data(gait: str) -> BranchData:
    """The whole ``gait`` branch, continued to both of its ends (seconds for the doubled ones;
    milliseconds where an earlier process of the same code stored it, ``_complete_branch``)."""
    b = _complete_branch(gait)
    pts = b.points()
    n = b.strides
    if b.born is not None:  # the doubled orbit starts at the parent's flip point
        pts = [b.born, *pts]
    orbits = np.array([_orbit(p.u[:2], float(p.u[2]), n) for p in pts])
    eig = [np.sort_complex(np.linalg.eigvals(p.jac[:, :2] + np.eye(2))) for p in pts]
    if b.born is not None:  # at its birth the doubled map is the parent's applied twice
        a = b.born.jac[:, :2] + np.eye(2)
        eig[0] = np.sort_complex(np.linalg.eigvals(a @ a))
    events: list[BranchEvent] = []
    if b.born is not None:
        parent = DOUBLED[gait][0]
        note = f"born at the flip of the {parent} gait"
        events.append(_event(gait, "start", b.born, note, squared=True))
    for sw in b.sweeps:
        flips = [e.point for e in sw.events if e.kind == "flip"]
        for e in sw.events:
            if e.kind == "flip":
                events.append(_event(gait, "flip", e.point, f"period-{2 * n} gait born here"))
            # a loss of stability at a flip is the flip itself; any other one is listed
            elif e.kind == "stability" and not any(
                abs(float(e.point.u[2] - f.u[2])) < 1e-8 for f in flips
            ):
                events.append(_event(gait, "stability", e.point, "max |eigenvalue| = 1"))
        end = sw.points[-1]
        kind = "end" if sw.direction > 0 or b.born is not None else "start"
        events.append(_event(gait, kind, end, _END_REASONS.get(sw.end, sw.end)))
    events.sort(key=lambda e: e.slope_rad)
    return BranchData(
        gait,
        n,
        np.array([float(p.u[2]) for p in pts]),
        orbits[:, :, 0],
        orbits[:, :, 1],
        np.array(eig),
        tuple(events),
    )


def stable_spans(gait: str) -> list[tuple[float, float]]:
    """Slope intervals where the ``gait`` branch is stable: between its ends and the located
    stability events, those whose middle is stable."""
    d = branch_data(gait)
    cuts = sorted(
        {float(d.slope_rad[0]), float(d.slope_rad[-1])}
        | {e.slope_rad for e in d.events if e.kind in ("stability", "flip")}
    )
    spans: list[tuple[float, float]] = []
    for a, b in pairwise(cuts):
        mid = 0.5 * (a + b)
        i = int(np.argmin(np.abs(d.slope_rad - mid)))
        if d.stable[i]:
            if spans and spans[-1][1] == a:
                spans[-1] = (spans[-1][0], b)
            else:
                spans.append((a, b))
    return spans


def first_flip(gait: str) -> BranchEvent | None:
    """The first flip (an eigenvalue through -1, towards larger slopes) on the ``gait`` branch,
    continuing it only as far as that; None if it ends first."""
    pt = _branch(gait).flip_point()
    n = _branch(gait).strides
    return None if pt is None else _event(gait, "flip", pt, f"period-{2 * n} gait born here")


def branch_summary(gait: str) -> dict:
    """Range, events (with the reasons a branch ends) and stable slopes of a branch."""
    d = branch_data(gait)
    return {
        "gait": gait,
        "period": d.period,
        "slope_from": float(d.slope_rad[0]),
        "slope_to": float(d.slope_rad[-1]),
        "stable_on": stable_spans(gait),
        "events": [
            {
                "kind": e.kind,
                "slope": e.slope_rad,
                "theta": e.theta,
                "theta_dot": e.theta_dot,
                "eigenvalues": [[z.real, z.imag] for z in e.eigenvalues],
                "note": e.note,
            }
            for e in d.events
        ],
        "points": len(d.slope_rad),
    }


def gait_table(
    slopes: list[float], gait: str = "long", stop_when_unstable: bool = True
) -> list[PassiveGait]:
    """Period-one gaits of the continued ``gait`` branch at those slopes (increasing), where it
    exists; with ``stop_when_unstable`` the table ends at the first unstable one."""
    out: list[PassiveGait] = []
    for slope in slopes:
        try:
            g = passive_gait(slope, gait)
        except NoGait:
            if out:
                break
            continue
        out.append(g)
        if stop_when_unstable and gait == "long" and not g.stable:
            break
    return out


#: Slopes the stack's scenarios walk on: ``prepare`` continues the long branch over them.
PREPARED_SLOPES_RAD = (SLOPE_MIN_RAD, 0.05)
#: where this process's first ``prepare`` took the long branch from: "cache" or "computed"
prepared_from: str | None = None


def prepare() -> None:
    """Continue the long branch over ``PREPARED_SLOPES_RAD`` now (about 1.5 s; read back from
    ``branch_cache`` in milliseconds where an earlier process of the same code stored it), so
    that a node's first look-ups cost one refinement each (a few ms); other slopes extend it on
    demand."""
    global prepared_from
    stored = None
    if "long" not in _BRANCHES:
        arrays = branch_cache.load("long")
        if arrays is not None:
            try:
                stored = _BRANCHES["long"] = _branch_from_arrays("long", arrays)
            except (ValueError, KeyError, TypeError, IndexError):
                stored = None
        prepared_from = "cache" if stored is not None else "computed"
    branch = _branch("long")
    if stored is None and branch.read_back_whole:  # (``_branch`` read the complete one)
        stored, prepared_from = branch, "cache"
    reach = [sw.reach for sw in branch.sweeps]
    for slope in PREPARED_SLOPES_RAD:
        branch.covers(slope)
    if stored is None or [sw.reach for sw in branch.sweeps] != reach:
        branch_cache.save("long", _branch_arrays(branch))


if __name__ == "__main__":  # python -m walker_ros.core.gait.poincare: store the prepared branch
    import time

    t0 = time.perf_counter()
    prepare()
    where = branch_cache.path_for("long")
    print(
        f"walker_ros: the long passive-gait branch prepared ({time.perf_counter() - t0:.1f} s"
        f"{', stored in ' + str(where) if where is not None and where.is_file() else ''})"
    )
