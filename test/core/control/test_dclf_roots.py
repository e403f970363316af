"""The DCLF step-length solve never misses a root: against an independent dense search.

Eq. 16 is written here again from the paper (not imported), sampled on 20,001 step angles and
every sign change refined with Brent's method. Whenever that search finds a step angle with
theta'_{k+1} = target, the law must find one too (V_{k+1} / V_k = 1 - lambda) and not call itself
saturated; when it finds none, the law must say ``saturated`` (or show a root that the
independent eq. 16 confirms). The array form (``step_angle_array``, the batch sweeps) must agree
with the scalar form on every state. The issue's case (lambda 0.35, a pull of -0.042 at step 10
on slope 0.006, flagged saturated with a V ratio of 0.64999994) is replayed through the
integrated closed loop."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from walker_ros.core.control.dclf import (
    DclfParams,
    dclf_step_command,
    step_angle_array,
    target_velocity,
)
from walker_ros.core.sim.closed_loop import run_scenario
from walker_ros.core.sim.scenario import parse_scenario


def eq16(td: float, phi: float, gamma: float) -> float:
    """theta'_{k+1} from theta'_k and the strike angle phi, no push-off (paper eq. 16); nan when
    the walker does not get to the strike or to the next mid-stance."""
    a_sq = td**2 + 2.0 * (math.cos(gamma) - math.cos(phi / 2.0 - gamma))
    if a_sq <= 0.0:
        return math.nan
    after = -math.sqrt(a_sq) * math.cos(phi)
    if after >= 0.0:
        return math.nan
    b_sq = after**2 - 2.0 * (math.cos(gamma) - math.cos(phi / 2.0 + gamma))
    return -math.sqrt(b_sq) if b_sq > 0.0 else math.nan


def dense_roots(td: float, target: float, gamma: float, lo: float, hi: float) -> list[float]:
    xs = np.linspace(lo, hi, 20001)
    with np.errstate(invalid="ignore"):
        a_sq = td**2 + 2.0 * (np.cos(gamma) - np.cos(xs / 2.0 - gamma))
        after = -np.sqrt(a_sq) * np.cos(xs)
        b_sq = after**2 - 2.0 * (np.cos(gamma) - np.cos(xs / 2.0 + gamma))
        f = np.where((a_sq > 0) & (after < 0) & (b_sq > 0), -np.sqrt(b_sq), np.nan) - target
    roots = []
    for i in np.flatnonzero(np.isfinite(f[:-1]) & np.isfinite(f[1:]) & (f[:-1] * f[1:] <= 0)):
        if f[i] == 0.0:
            roots.append(float(xs[i]))
            continue
        if f[i + 1] == 0.0:
            continue
        try:
            roots.append(brentq(lambda x: eq16(td, x, gamma) - target, xs[i], xs[i + 1]))
        except ValueError:  # eq. 16 undefined somewhere inside this cell: not a bracket
            pass
    return roots


def random_states(n: int, seed: int):
    rng = np.random.default_rng(seed)
    slope = rng.uniform(0.0006, 0.045, n)
    td = rng.uniform(-0.5, -0.005, n)
    ref = rng.uniform(-0.45, -0.02, n)
    lam = rng.uniform(0.05, 0.95, n)
    phi_ref = rng.uniform(-0.9, -0.1, n)
    keep = td**2 < np.cos(slope)
    return slope[keep], td[keep], ref[keep], lam[keep], phi_ref[keep]


@pytest.mark.parametrize("seed", [1, 2])
def test_the_law_finds_a_root_whenever_a_dense_search_does(seed):
    p0 = DclfParams()
    found = missed_by_dense = 0
    for slope, td, ref, lam, phi_ref in zip(*random_states(1500, seed), strict=True):
        p = DclfParams(lambda_=float(lam))
        cmd = dclf_step_command(0, float(td), float(ref), float(slope), float(phi_ref), p)
        target = ref + math.sqrt(1.0 - lam) * (td - ref)
        roots = dense_roots(td, target, slope, p0.phi_min_rad, p0.phi_max_rad)
        if roots:
            found += 1
            assert not cmd.saturated, (slope, td, ref, lam, roots, cmd.reason)
            e0, e1 = td - ref, eq16(td, cmd.phi_strike, slope) - ref
            assert abs(e1 * e1 / (e0 * e0) - (1.0 - lam)) < 1e-9
            # the branch rule: the root nearest the reference step angle
            assert abs(cmd.phi_strike - phi_ref) <= min(abs(r - phi_ref) for r in roots) + 1e-9
        elif not cmd.saturated:  # a root the dense grid stepped over: it must be real
            missed_by_dense += 1
            assert abs(eq16(td, cmd.phi_strike, slope) - target) < 1e-12
        assert p0.phi_min_rad <= cmd.phi_strike <= p0.phi_max_rad
    assert found > 500  # the states exercise the exact branch, not only saturation
    assert missed_by_dense <= 3


def test_the_array_form_agrees_with_the_scalar_form():
    slope, td, ref, lam, phi_ref = random_states(3000, 3)
    p = DclfParams()
    target = target_velocity(td, ref, lam)
    phi, sat = step_angle_array(td, target, slope, phi_ref, p)
    for i in range(td.shape[0]):
        cmd = dclf_step_command(0, td[i], ref[i], slope[i], phi_ref[i], DclfParams(lam[i]))
        assert bool(sat[i]) == cmd.saturated, i
        if not cmd.saturated:
            assert abs(phi[i] - cmd.phi_strike) < 1e-9, i
            assert abs(eq16(td[i], phi[i], slope[i]) - target[i]) < 1e-12


@pytest.mark.parametrize("reference", ["fixed", "robust"])
def test_the_issue_case_is_exact_in_the_closed_loop(reference):
    scn = parse_scenario(
        {
            "name": "issue_21_pull",
            "steps": 14,
            "lambda": 0.35,
            "slope": 0.006,
            "disturbances": [{"step": 10, "impulse": -0.042}],
            "reference": reference,
        }
    )
    run = run_scenario(scn)
    assert not run.fell
    rows = {r.step: r for r in run.rows}
    pulled = rows[10]
    assert pulled.impulse == -0.042
    assert not pulled.saturated
    assert abs(pulled.v_next_predicted / pulled.v_k - 0.65) < 1e-9
    if reference == "fixed":  # the reference does not move: the walked V ratio is the law's
        walked = (rows[11].theta_dot_mid - pulled.theta_dot_ref) ** 2 / pulled.v_k
        assert abs(walked - 0.65) < 1e-7
    assert run.summary["saturated_steps"] == 0
