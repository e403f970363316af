"""The computations behind make paper's figures, each against an independent computation: the
integrated closed loop, the Poincaré fixed points (themselves tested against DOP853) and the
closed form of eq. 13."""

from __future__ import annotations

import math

import numpy as np
import pytest

from walker_ros.analysis import studies
from walker_ros.core.gait.nominal_gait import nominal_gait
from walker_ros.core.gait.poincare import passive_gait
from walker_ros.core.sim import batch
from walker_ros.core.sim.closed_loop import run_scenario
from walker_ros.core.sim.scenario import parse_scenario

SLOPE = 0.009


def _scenario(control, pushes, steps, slope=SLOPE, **kw):
    return parse_scenario({
        "name": "t", "steps": steps, "slope": slope, "control": control, "lambda": 0.5,
        "disturbances": [{"step": k, "impulse": j} for k, j in pushes.items()], **kw,
    })  # fmt: skip


def test_the_pushed_passive_walker_equals_the_integrated_loop():
    pushes = {0: 0.02, 3: -0.012, 5: 0.006}
    res = run_scenario(_scenario("passive", pushes, 8))
    kicks = np.array([pushes.get(k, 0.0) for k in range(9)])
    fell, seen = studies.passive_walk(SLOPE, kicks)
    assert fell == -1
    assert np.max(np.abs(np.array(seen) - [r.theta_dot_mid for r in res.rows])) < 1e-9


def test_the_passive_walker_falls_where_the_integrated_loop_falls():
    res = run_scenario(_scenario("passive", {0: -0.04}, 8))
    fell, _ = studies.passive_walk(SLOPE, np.array([-0.04, 0, 0, 0, 0, 0, 0, 0]))
    assert res.fell and fell == next(r.step for r in res.rows if r.fell)


def test_random_pushes_on_the_batch_map_equal_the_integrated_dclf_loop():
    pushes = {0: 0.015, 1: -0.01, 2: 0.03, 4: -0.02}
    steps = 6
    res = run_scenario(_scenario("dclf", pushes, steps, reference="exact"))
    g = passive_gait(SLOPE)
    kicks = np.array([[pushes.get(k, 0.0) for k in range(steps)]])
    b = batch.walk_downhill(
        np.array([g.theta_dot_mid]), np.array([g.theta_dot_mid]), np.array([g.phi_strike]),
        SLOPE, np.array([0.5]), steps, impulses=kicks,
    )  # fmt: skip
    assert b.fell_at[0] == -1
    loop = [r.theta_dot_mid for r in res.rows]
    assert np.max(np.abs(b.theta_dot_mid[0] - loop)) < 1e-8


def test_a_push_out_of_the_admissible_region_falls_at_that_step():
    g = passive_gait(SLOPE)
    kicks = np.zeros((2, 5))
    kicks[0, 3] = -0.2  # theta' > 0 after it: falls backward at mid-stance 3
    b = batch.walk_downhill(
        np.full(2, g.theta_dot_mid), np.full(2, g.theta_dot_mid), np.full(2, g.phi_strike),
        SLOPE, np.full(2, 0.5), 5, impulses=kicks,
    )  # fmt: skip
    assert list(b.fell_at) == [3, -1]
    with pytest.raises(ValueError, match="shape"):
        batch.walk_downhill(np.zeros(2) - 0.06, np.zeros(2) - 0.06, np.zeros(2) - 0.4, SLOPE,
                            np.full(2, 0.5), 5, impulses=np.zeros((2, 4)))  # fmt: skip


@pytest.mark.parametrize("lam", [0.2, 0.7])
def test_floquet_multipliers_of_the_integrated_loop_are_sqrt_one_minus_lambda(lam):
    m = studies.mid_stance_map_jacobian(SLOPE, lam)
    assert abs(m.multipliers[0] - math.sqrt(1 - lam)) < 1e-6
    assert np.max(np.abs(m.multipliers[1:])) < 1e-6
    assert m.fixed_point_residual < 1e-10


@pytest.mark.parametrize("lam", [0.2, 0.7])
def test_the_clearance_swing_leaves_the_dclf_multiplier_alone(lam):
    # the swing constraint does not act on the stance (massless swing leg), so the DCLF law's
    # rate stays; the swing's own state is not reset at the strike as the passive swing after the
    # cubic's is, and its multipliers only have to die out faster than the stance error
    m = studies.mid_stance_map_jacobian(SLOPE, lam, swing_planner="clearance")
    assert abs(m.multipliers[0] - math.sqrt(1 - lam)) < 1e-6
    assert np.max(np.abs(m.multipliers[1:])) < 0.1 * math.sqrt(1 - lam)
    assert m.fixed_point_residual < 1e-10


def test_passive_multipliers_on_the_mid_stance_section_equal_the_stride_map_eigenvalues():
    m = studies.mid_stance_map_jacobian(SLOPE, 0.5, passive=True)
    stride = sorted(passive_gait(SLOPE).eigenvalues, key=lambda e: e.imag)
    mid = sorted(m.multipliers[:2], key=lambda e: e.imag)
    assert np.max(np.abs(np.array(mid) - np.array(stride))) < 1e-6
    assert abs(m.multipliers[2]) < 1e-6


def test_every_passive_gait_lies_on_the_steady_step_angle_map():
    gaits = [passive_gait(s) for s in (0.004, 0.009, 0.013)]
    short, long_ = studies.steady_step_angles(
        np.array([g.theta_dot_mid for g in gaits]), np.array([g.slope_rad for g in gaits]),
        n=20000,
    )  # fmt: skip
    assert np.max(np.abs(short - [g.phi_strike for g in gaits])) < 1e-6
    assert np.allclose(short, long_)


def test_eq21_refit_recovers_known_coefficients():
    x = np.linspace(0.2, 0.5, 12)
    a, b, worst = studies.eq21_refit(x, -(0.15 * x + 0.002))
    assert abs(a - 0.15) < 1e-12 and abs(b - 0.002) < 1e-12 and worst < 1e-12


def test_steady_push_off_gait_equals_the_integrated_loop_on_flat_ground():
    nom = nominal_gait(0.0)
    pred = studies.steady_push_off_gait(nom.theta_dot_ideal, nom.phi_ideal, 0.0)
    res = run_scenario(_scenario("dclf", {}, 6, slope=0.0))
    r = res.rows[3]
    assert abs(r.push_off - pred.push_off) < 1e-9
    step_time = res.rows[4].time - res.rows[3].time  # mid-stance to mid-stance, integrated
    assert abs(step_time - pred.step_time) < 1e-6
    assert abs(pred.speed - nom.speed) < 1e-6  # the nominal gait's speed by construction


def test_first_passage_counts_falls_and_censors_survivors():
    fp = studies.random_push_first_passage("dclf", SLOPE, 0.08, 30, 50, seed=3)
    assert fp.falls > 0 and fp.steps_walked.max() <= 50
    assert fp.mean_first_passage == pytest.approx(fp.steps_walked.sum() / fp.falls)
    again = studies.random_push_first_passage("dclf", SLOPE, 0.08, 30, 50, seed=3)
    assert np.array_equal(fp.steps_walked, again.steps_walked)
    p = studies.random_push_first_passage("passive", SLOPE, 0.08, 5, 20, seed=3)
    assert p.falls == 5 and p.mean_first_passage < fp.mean_first_passage


def test_the_state_basin_against_dop853_and_the_energy_of_the_stance():
    """The (theta, theta') basin after a strike: inside and outside starts of the passive basin
    checked by an independent DOP853 integration of the same strides; the DCLF basin's first half
    step checked against the stance energy (a start that cannot reach mid-stance is outside)."""
    from reference_dop853 import stride_n

    g = passive_gait(SLOPE)
    th = np.linspace(g.theta - 0.03, g.theta + 0.06, 10)
    thd = np.linspace(g.theta_dot - 0.06, g.theta_dot + 0.02, 9)
    b = studies.state_basin(SLOPE, th, thd, steps=20)
    assert b.passive.any() and (~b.passive).any() and b.dclf.sum() > b.passive.sum()
    fp = np.array(b.fixed_point)
    checked = 0
    for i, j in zip(*np.nonzero(b.passive), strict=True):
        x = stride_n(np.array([th[i], thd[j]]), SLOPE, 20)
        assert np.max(np.abs(x - fp)) < 1e-3, (th[i], thd[j])
        checked += 1
    assert checked >= 3
    outside = 0  # (DOP853 has no eq. 9 check: a start refused for lifting off may converge there)
    for i, j in list(zip(*np.nonzero(~b.passive), strict=True))[:8]:
        try:
            x = stride_n(np.array([th[i], thd[j]]), SLOPE, 20)
        except (RuntimeError, ValueError):  # no mid-stance or no strike: it falls
            outside += 1
            continue
        outside += int(not (np.all(np.isfinite(x)) and np.max(np.abs(x - fp)) < 1e-3))
    assert outside >= 4
    # too slow to reach mid-stance: theta'^2 < 2 (cos(slope) - cos(theta - slope))
    slow = studies.state_basin(SLOPE, np.array([0.3]), np.array([-0.02, 0.01]))
    assert not slow.dclf.any() and not slow.passive.any()
