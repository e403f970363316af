"""Many DCLF walkers at once: the step-to-step map (eq. 16) vectorised over walkers with NumPy.

The swing controller puts every heel strike exactly at the commanded angle (swing_control.py), and
during stance theta'^2/2 + cos(theta - slope) is conserved, so the mid-stance-to-mid-stance motion
of the controlled walker is the closed-form map of eq. 16: no integration is needed to know the next
mid-stance velocity. This module applies it (``step_map``'s array forms), the DCLF law
(``dclf.step_angle_array``: the same branch rule and limits, solved by vectorised bracketing and
bisection) and the admissibility checks of eq. 9 to arrays of walkers. It agrees with the integrated
closed loop to the precision of its strike placement (tested at 1e-9) and is what the robustness
sweeps run on.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from walker_ros.core.control.dclf import LAMBDA, DclfParams, step_angle_array, target_velocity
from walker_ros.core.gait.step_map import next_theta_dot_mid_array, strike_admissible_array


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
    lambda_: np.ndarray | float | None,
    steps: int,
    impulse_at_0: np.ndarray | None = None,
    params: DclfParams | None = None,
    impulses: np.ndarray | None = None,
) -> BatchResult:
    """DCLF walkers on constant slopes with a fixed reference (the paper's push/pull scenarios),
    optionally pushed at mid-stance 0 (theta' -= J cos(slope), as hybrid_sim's hip impulse), and
    with ``impulses[:, k]`` (shape (walkers, steps)) applied at mid-stance k before the law acts
    (random pushes; a walker pushed out of eq. 9's region falls at that step).

    The rate has one source: ``lambda_`` (one per walker or one for all) if given, else
    ``params.lambda_``; ``params`` gives the step-angle limits and the grid."""
    p = params or DclfParams()
    td = np.asarray(theta_dot_0, dtype=float).copy()
    n = td.shape[0]
    slope = np.broadcast_to(np.asarray(slope, dtype=float), (n,))
    ref = np.broadcast_to(np.asarray(theta_dot_ref, dtype=float), (n,))
    pref = np.broadcast_to(np.asarray(phi_ref, dtype=float), (n,))
    lam = np.broadcast_to(np.asarray(p.lambda_ if lambda_ is None else lambda_, dtype=float), (n,))
    lo, hi = LAMBDA.range or (0.0, 1.0)
    if not np.all((lam >= lo) & (lam <= hi)):
        raise ValueError(f"lambda must be in {LAMBDA.allowed()}")
    if impulse_at_0 is not None:
        td = td - np.asarray(impulse_at_0, dtype=float) * np.cos(slope)
    if impulses is not None:
        impulses = np.asarray(impulses, dtype=float)
        if impulses.shape != (n, steps):
            raise ValueError(f"impulses must have shape {(n, steps)}, got {impulses.shape}")
        td = td - impulses[:, 0] * np.cos(slope)
    out = np.full((n, steps + 1), np.nan)
    sat = np.zeros((n, steps), dtype=bool)
    fell = np.full(n, -1)
    alive = (td < 0.0) & (td * td < np.cos(slope))
    fell[~alive] = 0
    out[alive, 0] = td[alive]
    for k in range(steps):
        if impulses is not None and k > 0:
            td = td - impulses[:, k] * np.cos(slope)
            inside = (td < 0.0) & (td * td < np.cos(slope))
            fell[alive & ~inside] = k
            alive &= inside
            td = np.where(alive, td, np.nan)
            out[:, k] = td
        target = target_velocity(td, ref, lam)
        phi, s = step_angle_array(td, target, slope, pref, p)
        nxt = next_theta_dot_mid_array(td, phi, 0.0, slope)
        ok = alive & strike_admissible_array(td, phi, slope) & np.isfinite(nxt)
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
