"""The slope estimator against the true slope, with and without sensor noise."""

from __future__ import annotations

import numpy as np

from walker_ros.core.control.slope_estimator import SlopeEstimator, SlopeEstimatorParams


def test_estimator_follows_slope_changes_with_noise():
    rng = np.random.default_rng(3)
    sigma = 0.002
    est = SlopeEstimator(
        SlopeEstimatorParams(initial_slope_rad=0.001, measurement_variance=2 * sigma**2)
    )
    truth = [0.001] * 5 + [0.02] * 10 + [0.005] * 10
    errors = []
    for k, slope in enumerate(truth):
        theta = -0.2
        phi = 2 * theta + rng.normal(0, sigma)
        beta = theta - slope + rng.normal(0, sigma)
        e = est.update(k, phi, beta)
        errors.append((k, abs(e.slope_rad - slope), e.variance, e.change_detected))
    assert errors[5][3] and errors[15][3]  # both changes detected at their first strike
    for k0 in (5, 15):
        settled = [err for k, err, _, _ in errors if k0 + 3 <= k < k0 + 10]
        assert max(settled) < 3 * sigma
    assert errors[-1][2] < 2 * sigma**2  # the variance shrinks as strikes accumulate


def test_estimator_is_accurate_without_noise():
    est = SlopeEstimator(SlopeEstimatorParams())
    e = est.update(0, -0.4, -0.2 - 0.013)
    assert abs(e.slope_rad - 0.013) < 1e-9  # Kalman gain 1 - 1e-8 with the default variances


def test_a_stance_measurement_refines_the_strike_and_catches_a_change_it_let_through():
    from walker_ros.core.control.slope_estimator import SlopeEstimator, SlopeEstimatorParams

    r = 2.5e-6  # one strike at 1e-3 rad noise
    est = SlopeEstimator(SlopeEstimatorParams(initial_slope_rad=0.019, initial_variance=r,
                                              measurement_variance=r))  # fmt: skip
    # a change to 0.010 measured 0.0182 at the strike: inside the gate, barely moves the estimate
    e1 = est.update(1, 2 * (0.0182 + 0.1), 0.1)
    assert not e1.change_detected and e1.slope_rad > 0.0185
    # the stance's own motion says 0.0100 +- 3e-4: outside the gate, restart from both
    e2 = est.update_from_stance(1, 0.0100, 9e-8)
    assert e2.change_detected
    w = r / (r + 9e-8)
    assert abs(e2.slope_rad - (0.0100 + (1 - w) * (0.0182 - 0.0100))) < 1e-12
    assert e2.variance < 9e-8
    # a consistent one is an ordinary Kalman update
    e3 = est.update_from_stance(2, e2.slope_rad + 1e-4, 9e-8)
    assert not e3.change_detected and e2.slope_rad < e3.slope_rad < e2.slope_rad + 1e-4
