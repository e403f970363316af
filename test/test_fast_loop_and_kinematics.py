"""The fast single-walker loop against the integrated closed loop and a finite-difference check
of its Newton derivative; the walk's geometry against the model's own height formula."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.closed_loop_runs import pushed_dclf_rows

from walker_ros.core import batch, fast_loop
from walker_ros.core.kinematics import FootTrack, Point, pose
from walker_ros.core.model import WalkerState, swing_foot_height
from walker_ros.core.poincare import passive_gait
from walker_ros.core.step_map import next_theta_dot_mid


@pytest.mark.parametrize(("impulse", "lam"), [(0.03, 0.5), (-0.025, 0.2), (0.08, 0.7)])
def test_fast_loop_equals_the_integrated_closed_loop(impulse, lam):
    slope = 0.009
    rows = pushed_dclf_rows(impulse, lam, slope)
    g = passive_gait(slope)
    td0 = rows[0].theta_dot_mid + impulse * math.cos(slope)  # before the push
    run = fast_loop.walk(td0, rows[0].theta_dot_ref, g.phi_strike, slope, lam, 8, impulse)
    assert not run.fell
    assert np.max(np.abs(np.array(run.theta_dot_mid) - [r.theta_dot_mid for r in rows])) < 1e-9
    assert np.max(np.abs(np.array(run.phi_strike) - [r.phi_strike for r in rows[:-1]])) < 1e-9


@pytest.mark.parametrize(
    ("td", "phi", "slope"), [(-0.06, -0.4, 0.009), (-0.3, -0.7, 0.02), (-0.2, -0.2, -0.01)]
)
def test_newton_derivatives_match_finite_differences_of_eq_16(td, phi, slope):
    h = 1e-6
    fd = (
        next_theta_dot_mid(td, phi + h, 0.0, slope) - next_theta_dot_mid(td, phi - h, 0.0, slope)
    ) / (2 * h)
    f, df = fast_loop._map_and_slope(td, phi, slope)
    assert f == pytest.approx(next_theta_dot_mid(td, phi, 0.0, slope), abs=1e-15)
    assert df == pytest.approx(fd, rel=1e-7)
    fv, dfv = batch.map_and_derivative(np.array([td]), np.array([phi]), np.array([slope]))
    assert fv[0] == pytest.approx(f, abs=1e-15) and dfv[0] == pytest.approx(df, rel=1e-12)


def test_pose_has_rigid_legs_and_the_model_foot_height():
    slope = 0.03
    for theta, phi in [(-0.1, -0.3), (0.15, 0.2), (-0.2, -0.4)]:
        p = pose(Point(0.0, 0.0), WalkerState(theta, -0.2, phi, 0.0), slope)
        assert math.dist(p.stance_foot, p.hip) == pytest.approx(1.0, abs=1e-14)
        assert math.dist(p.hip, p.swing_foot) == pytest.approx(1.0, abs=1e-14)
        # height above the slope line through the stance foot, in the world frame
        n = (math.sin(slope), math.cos(slope))  # slope normal
        height = p.swing_foot.x * n[0] + p.swing_foot.z * n[1]
        assert height == pytest.approx(swing_foot_height(theta, phi), abs=1e-14)
    # at a heel strike (phi = 2 theta) the swing foot is on the ground, a step length ahead
    track = FootTrack()
    track.on_strike(WalkerState(-0.2, -0.2, -0.4, 0.0), slope)
    step = 2 * math.sin(0.2)
    assert track.stance_foot.x == pytest.approx(step * math.cos(slope), abs=1e-14)
    assert track.stance_foot.z == pytest.approx(-step * math.sin(slope), abs=1e-14)
