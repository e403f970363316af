"""Pseudo-arclength continuation of the zeros of G(x, p) = 0 (x in R^n, one parameter p).

The unknown is u = (x, p) in R^(n+1); a branch is a curve of zeros. From a point u_i with unit
tangent t_i (the null vector of the n x (n+1) Jacobian DG, oriented like the previous one) the
predictor u_i + h t_i is corrected by Newton's method on the bordered system

    G(u) = 0,   t_i . (u - u_i) = h,

which stays regular through folds (turning points in p), where natural continuation in p fails.
Between accepted points *test functions* are watched for a change of sign; a zero is located on
the branch by regula falsi in the arclength s (each trial point corrected onto the branch with the
hyperplane t_i . (u - u_i) = s):

- ``fold``: the p-component of the oriented tangent (dp/ds) changes sign;
- user tests, e.g. an eigenvalue of a map's Jacobian crossing -1 (a flip, period doubling);
- *stop* tests end the branch where they become negative (a parameter bound, a physical limit).

At a flip of a map's fixed point the period-doubled branch is found by ``switch_at_flip``: the
fixed points of the two-fold map pass through the flip point along the critical eigenvector.

Plain NumPy; the residual may raise one of ``failures`` where it is undefined (the step is then
retried shorter). Nothing here knows about walkers.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from walker_ros.core.dynamics.roots import illinois

Residual = Callable[[np.ndarray], np.ndarray]
#: test(u, dG(u), oriented unit tangent) -> float
Test = Callable[[np.ndarray, np.ndarray, np.ndarray], float]


class ContinuationError(RuntimeError):
    """The corrector did not converge, or the residual is undefined there."""


def fd_jacobian(residual: Residual, u: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian of ``residual`` at ``u`` (n x (n+1))."""
    g0 = residual(u)
    jac = np.empty((g0.size, u.size))
    for j in range(u.size):
        du = np.zeros_like(u)
        du[j] = eps
        jac[:, j] = (residual(u + du) - residual(u - du)) / (2.0 * eps)
    return jac


def unit_tangent(jac: np.ndarray, orient: np.ndarray | None = None) -> np.ndarray:
    """The unit null vector of the n x (n+1) Jacobian, with t . orient >= 0."""
    _, _, vt = np.linalg.svd(jac)
    t = vt[-1].copy()
    if orient is not None and float(t @ orient) < 0.0:
        t = -t
    return t


@dataclass(frozen=True)
class Settings:
    """Step control and tolerances of a continuation run."""

    h0: float = 1e-3  # first arclength step
    h_min: float = 1e-9
    h_max: float = 5e-3
    tol: float = 1e-12  # Newton: max |du| at convergence
    max_newton: int = 12
    max_turn_rad: float = 0.2  # largest angle between successive tangents
    max_points: int = 5000
    fd_eps: float = 1e-6
    grow: float = 1.4


@dataclass(frozen=True)
class Point:
    """An accepted point of a branch: u = (x, p), dG(u) and the oriented unit tangent."""

    u: np.ndarray
    jac: np.ndarray
    tangent: np.ndarray


@dataclass(frozen=True)
class Event:
    """A located zero of a test function: ``kind`` is the test's name (or ``fold``); it lies
    between the accepted points ``index - 1`` and ``index``."""

    kind: str
    point: Point
    index: int


@dataclass
class Branch:
    """Accepted points in order of arclength, the events located on the way, and why it ended."""

    points: list[Point] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    stop_reason: str = ""

    @property
    def u(self) -> np.ndarray:
        return np.array([pt.u for pt in self.points])


class Continuation:
    """Continuation of G(u) = 0 with the given tests (see the module docstring)."""

    def __init__(
        self,
        residual: Residual,
        settings: Settings | None = None,
        tests: Mapping[str, Test] | None = None,
        stops: Mapping[str, Test] | None = None,
        failures: tuple[type[BaseException], ...] = (),
        jacobian: Callable[[np.ndarray], np.ndarray] | None = None,
        stop_at_fold: bool = False,
    ) -> None:
        self.residual = residual
        self.s = settings or Settings()
        self.tests = dict(tests or {})
        self.stops = dict(stops or {})
        self.failures: tuple[type[BaseException], ...] = (
            ContinuationError,
            np.linalg.LinAlgError,
            *failures,
        )
        self._jacobian = jacobian
        self.stop_at_fold = stop_at_fold

    def jacobian(self, u: np.ndarray) -> np.ndarray:
        if self._jacobian is not None:
            return self._jacobian(u)
        return fd_jacobian(self.residual, u, self.s.fd_eps)

    # -- the corrector ------------------------------------------------------------------------
    def correct(
        self, u_pred: np.ndarray, normal: np.ndarray, offset: float, orient: np.ndarray
    ) -> tuple[Point, int]:
        """Newton on G(u) = 0, normal . u = offset, from ``u_pred``; returns the point and the
        number of iterations. The Jacobian is refreshed at every iteration (quadratic
        convergence; the maps here are cheap)."""
        u = np.array(u_pred, dtype=float)
        for it in range(1, self.s.max_newton + 1):
            jac = self.jacobian(u)
            r = np.concatenate([self.residual(u), [float(normal @ u) - offset]])
            du = np.linalg.solve(np.vstack([jac, normal]), -r)
            u = u + du
            if not np.all(np.isfinite(u)):
                raise ContinuationError("the corrector diverged")
            if float(np.max(np.abs(du))) < self.s.tol:
                jac = self.jacobian(u)
                return Point(u, jac, unit_tangent(jac, orient)), it
        raise ContinuationError(f"no convergence in {self.s.max_newton} Newton iterations")

    def point_at(self, base: Point, s: float) -> Point:
        """The branch point at arclength offset ``s`` from ``base`` along its tangent."""
        t = base.tangent
        pt, _ = self.correct(base.u + s * t, t, float(t @ base.u) + s, t)
        return pt

    def start(self, u0: np.ndarray, direction: np.ndarray) -> Point:
        """Correct ``u0`` onto the branch (hyperplane through u0 normal to ``direction``) and
        orient the tangent along ``direction``."""
        d = np.asarray(direction, dtype=float)
        d = d / np.linalg.norm(d)
        pt, _ = self.correct(np.asarray(u0, dtype=float), d, float(d @ u0), d)
        return pt

    # -- test functions -----------------------------------------------------------------------
    def _values(self, pt: Point) -> dict[str, float]:
        vals = {"fold": float(pt.tangent[-1])}
        for name, f in self.tests.items():
            vals[name] = float(f(pt.u, pt.jac, pt.tangent))
        for name, f in self.stops.items():
            vals["stop:" + name] = float(f(pt.u, pt.jac, pt.tangent))
        return vals

    def _test(self, name: str) -> Test:
        if name == "fold":
            return lambda u, jac, t: float(t[-1])
        if name.startswith("stop:"):
            return self.stops[name[5:]]
        return self.tests[name]

    def locate(self, base: Point, nxt: Point, name: str, f0: float, f1: float) -> Point:
        """The zero of test ``name`` between the consecutive points ``base`` and ``nxt``
        (values f0, f1 of opposite signs): Illinois regula falsi in the arclength."""
        f = self._test(name)

        def value_at(s: float) -> tuple[float, Point]:
            pt = self.point_at(base, s)
            return float(f(pt.u, pt.jac, pt.tangent)), pt

        hi = float(base.tangent @ (nxt.u - base.u))
        _, best = illinois(value_at, 0.0, hi, f0, f1, nxt, 60, 1e-14, 1e-13)
        return best

    # -- the run ------------------------------------------------------------------------------
    def run(self, first: Point) -> Branch:
        """Continue from ``first`` along its tangent until a stop test turns negative (or a fold
        with ``stop_at_fold``), the step gets shorter than ``h_min``, or ``max_points``."""
        s = self.s
        branch = Branch(points=[first])
        for name, v in self._values(first).items():
            if name.startswith("stop:") and v < 0.0:
                branch.stop_reason = name[5:]
                return branch
        cur, vals, h = first, self._values(first), s.h0
        while len(branch.points) < s.max_points:
            if h < s.h_min:
                branch.stop_reason = "step too short (the residual is undefined or singular ahead)"
                return branch
            t = cur.tangent
            try:
                nxt, iters = self.correct(cur.u + h * t, t, float(t @ cur.u) + h, t)
            except self.failures:
                h *= 0.5
                continue
            cos_turn = float(np.clip(nxt.tangent @ t, -1.0, 1.0))
            if np.arccos(cos_turn) > s.max_turn_rad or np.linalg.norm(nxt.u - cur.u) > 2.0 * h:
                h *= 0.5
                continue
            new_vals = self._values(nxt)
            index = len(branch.points)
            stopped = ""
            for name in vals:
                a, b = vals[name], new_vals[name]
                if not (a > 0.0 >= b or a < 0.0 <= b) or not np.isfinite(a * b):
                    continue
                if name.startswith("stop:"):
                    if a > 0.0:
                        try:
                            end = self.locate(cur, nxt, name, a, b)
                        except self.failures:
                            end = cur
                        branch.events.append(Event(name[5:], end, index))
                        branch.points.append(end)
                        stopped = name[5:]
                        break
                    continue
                try:
                    located = self.locate(cur, nxt, name, a, b)
                except self.failures:
                    located = nxt
                branch.events.append(Event(name, located, index))
                if name == "fold" and self.stop_at_fold:
                    branch.points.append(located)
                    stopped = "fold"
                    break
            if stopped:
                branch.stop_reason = stopped
                return branch
            branch.points.append(nxt)
            cur, vals = nxt, new_vals
            h = min(h * (s.grow if iters <= 3 else 1.0 if iters <= 5 else 0.5), s.h_max)
        branch.stop_reason = "max_points"
        return branch


def flip_test(n: int) -> Test:
    """Test for an eigenvalue of a map's Jacobian A (residual G = F(x) - x, so A = dG/dx + I)
    crossing -1: det(A + I), which changes sign exactly there (complex pairs give |1 + l|^2)."""

    def test(u: np.ndarray, jac: np.ndarray, t: np.ndarray) -> float:
        return float(np.linalg.det(jac[:, :n] + 2.0 * np.eye(n)))

    return test


def flip_direction(jac: np.ndarray) -> np.ndarray:
    """The critical eigenvector (eigenvalue nearest -1) of the map's Jacobian at a flip."""
    n = jac.shape[0]
    a = jac[:, :n] + np.eye(n)
    w, v = np.linalg.eig(a)
    k = int(np.argmin(np.abs(w + 1.0)))
    vec = np.real(v[:, k])
    return vec / np.linalg.norm(vec)


def switch_at_flip(
    doubled: Continuation, flip: Point, amplitude: float = 1e-3
) -> tuple[Point, np.ndarray]:
    """First point of the period-doubled branch born at ``flip`` (a located flip of the map F).

    The fixed points of F o F near a flip (x_f, p_f) lie along the critical eigenvector v:
    x = x_f + a v + O(a^2), p = p_f + O(a^2). The point with the v-component ``amplitude`` is
    found by the corrector of ``doubled`` (the continuation of F o F) on the hyperplane
    v . (x - x_f) = amplitude. Returns the point and v."""
    n = flip.jac.shape[0]
    v = flip_direction(flip.jac)
    normal = np.concatenate([v, [0.0]])
    u0 = flip.u + amplitude * normal
    pt, _ = doubled.correct(u0, normal, float(normal @ flip.u) + amplitude, normal)
    assert pt.u.size == n + 1
    return pt, v
