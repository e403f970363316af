"""Many DCLF walkers at once: the step-to-step map (eq. 16) vectorised over walkers with NumPy.

The swing controller puts every heel strike exactly at the commanded angle (swing_control.py), and
during stance theta'^2/2 + cos(theta - slope) is conserved, so the mid-stance-to-mid-stance motion
of the controlled walker is the closed-form map of eq. 16: no integration is needed to know the
next mid-stance velocity. This module applies it, the DCLF law (eq. 11-13, same branch rule and
limits as dclf.py, solved by vectorised bracketing and bisection) and the admissibility checks of
eq. 9 to arrays of walkers. It agrees with the integrated closed loop to the precision of its
strike placement (tested at 1e-9) and is what the robustness sweeps run on.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from walker_ros.core.dclf import DclfParams

ArrayLike = np.ndarray | float


def next_theta_dot_mid(
    theta_dot_mid: ArrayLike, phi: ArrayLike, push_off: ArrayLike, slope: ArrayLike
) -> np.ndarray:
    """Eq. 16 for arrays; nan where the walker does not reach the next mid-stance."""
    with np.errstate(invalid="ignore"):
        a = np.sqrt(theta_dot_mid**2 + 2.0 * (np.cos(slope) - np.cos(0.5 * phi - slope)))
        tdp = -a * np.cos(phi) + push_off * np.sin(phi)
        sq = tdp * tdp - 2.0 * (np.cos(slope) - np.cos(0.5 * phi + slope))
        out = -np.sqrt(sq)
    return np.where(tdp < 0.0, out, np.nan)


def map_and_derivative(
    td: np.ndarray, phi: np.ndarray, slope: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 16 (no push-off) and its derivative with respect to phi, for Newton steps."""
    with np.errstate(invalid="ignore", divide="ignore"):
        c0 = np.cos(slope)
        a = np.sqrt(td * td + 2.0 * (c0 - np.cos(0.5 * phi - slope)))
        da = np.sin(0.5 * phi - slope) * 0.5 / a
        cp, sp = np.cos(phi), np.sin(phi)
        tdp = -a * cp
        dtdp = -da * cp + a * sp
        b = np.sqrt(tdp * tdp - 2.0 * (c0 - np.cos(0.5 * phi + slope)))
        db = (tdp * dtdp - np.sin(0.5 * phi + slope) * 0.5) / b
    return np.where(tdp < 0.0, -b, np.nan), -db


def strike_admissible(theta_dot_mid: np.ndarray, phi: np.ndarray, slope: np.ndarray) -> np.ndarray:
    """The stance foot stays on the ground up to a strike at ``phi`` (eq. 9 at theta = phi/2):
    theta'^2 < cos(theta - slope) is tightest just before the strike."""
    a2 = theta_dot_mid**2 + 2.0 * (np.cos(slope) - np.cos(0.5 * phi - slope))
    return (a2 > 0.0) & (a2 < np.cos(0.5 * phi - slope))


def dclf_phi(
    theta_dot_mid: np.ndarray,
    target: np.ndarray,
    slope: np.ndarray,
    phi_ref: np.ndarray,
    p: DclfParams,
    bisections: int = 8,
    newton: int = 4,
) -> tuple[np.ndarray, np.ndarray]:
    """Step angle with eq. 16 = target (root nearest phi_ref), and a saturation flag.

    The grid brackets every root; the one nearest phi_ref is narrowed by bisection and finished
    by Newton steps kept inside its bracket (quadratic convergence to about 1e-15)."""
    n = theta_dot_mid.shape[0]
    grid = np.linspace(p.phi_min_rad, p.phi_max_rad, p.grid_points)
    f = next_theta_dot_mid(theta_dot_mid[:, None], grid[None, :], 0.0, slope[:, None])
    f = f - target[:, None]
    s0, s1 = f[:, :-1], f[:, 1:]
    bracket = (s0 * s1 <= 0.0) & np.isfinite(s0) & np.isfinite(s1)
    mid = 0.5 * (grid[:-1] + grid[1:])
    dist = np.where(bracket, np.abs(mid[None, :] - phi_ref[:, None]), np.inf)
    j = np.argmin(dist, axis=1)
    has = np.isfinite(dist[np.arange(n), j])
    lo, hi = grid[j].copy(), grid[j + 1].copy()
    flo = f[np.arange(n), j]
    for _ in range(bisections):
        m = 0.5 * (lo + hi)
        fm = next_theta_dot_mid(theta_dot_mid, m, 0.0, slope) - target
        left = np.sign(fm) == np.sign(flo)
        lo = np.where(left, m, lo)
        flo = np.where(left, fm, flo)
        hi = np.where(left, hi, m)
    phi = 0.5 * (lo + hi)
    for _ in range(newton):
        fm, dfm = map_and_derivative(theta_dot_mid, phi, slope)
        phi = np.clip(phi - (fm - target) / dfm, lo, hi)
    # No root in the limits: the admissible grid angle that comes closest (saturated).
    absf = np.where(np.isfinite(f), np.abs(f), np.inf)
    best = grid[np.argmin(absf, axis=1)]
    phi = np.where(has, phi, best)
    return phi, ~has


@dataclass(frozen=True)
class BatchResult:
    theta_dot_mid: np.ndarray  # (walkers, steps + 1); nan after a fall
    fell_at: np.ndarray  # step of the fall, -1 if none
    saturated: np.ndarray  # (walkers, steps)


def walk_downhill(
    theta_dot_0: np.ndarray,
    theta_dot_ref: np.ndarray,
    phi_ref: np.ndarray,
    slope: np.ndarray,
    lambda_: np.ndarray,
    steps: int,
    impulse_at_0: np.ndarray | None = None,
    params: DclfParams | None = None,
) -> BatchResult:
    """DCLF walkers on constant slopes with a fixed reference (the paper's push/pull scenarios),
    optionally pushed at mid-stance 0 (theta' -= J cos(slope), as hybrid_sim's hip impulse)."""
    p = params or DclfParams()
    td = np.asarray(theta_dot_0, dtype=float).copy()
    n = td.shape[0]
    slope = np.broadcast_to(np.asarray(slope, dtype=float), (n,))
    ref = np.broadcast_to(np.asarray(theta_dot_ref, dtype=float), (n,))
    pref = np.broadcast_to(np.asarray(phi_ref, dtype=float), (n,))
    lam = np.broadcast_to(np.asarray(lambda_, dtype=float), (n,))
    if impulse_at_0 is not None:
        td = td - np.asarray(impulse_at_0, dtype=float) * np.cos(slope)
    out = np.full((n, steps + 1), np.nan)
    sat = np.zeros((n, steps), dtype=bool)
    fell = np.full(n, -1)
    alive = (td < 0.0) & (td * td < np.cos(slope))
    fell[~alive] = 0
    out[alive, 0] = td[alive]
    for k in range(steps):
        target = ref + np.sqrt(1.0 - lam) * (td - ref)  # eq. 12, same-sign branch
        phi, s = dclf_phi(td, target, slope, pref, p)
        nxt = next_theta_dot_mid(td, phi, 0.0, slope)
        ok = alive & strike_admissible(td, phi, slope) & np.isfinite(nxt)
        newly = alive & ~ok
        fell[newly] = k
        alive = ok
        td = np.where(alive, nxt, np.nan)
        out[:, k + 1] = td
        sat[:, k] = s & alive
    return BatchResult(out, fell, sat)


def steps_to_converge(
    theta_dot_mid: np.ndarray, theta_dot_ref: np.ndarray, tol: float
) -> np.ndarray:
    """Per walker: first step after which |theta'_k - ref| stays below tol (-1: never / fell)."""
    err = np.abs(theta_dot_mid - np.asarray(theta_dot_ref, dtype=float)[:, None])
    bad = ~(err < tol)  # nan counts as bad
    n_steps = theta_dot_mid.shape[1]
    last_bad = np.where(bad.any(axis=1), n_steps - 1 - np.argmax(bad[:, ::-1], axis=1), -1)
    res = last_bad + 1
    return np.where(last_bad == n_steps - 1, -1, res)
