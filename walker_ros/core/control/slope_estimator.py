"""Slope estimation from what a robot measures: the hip angle and the stance leg's angle to gravity.

At a heel strike both feet are on the ground and the slope normal bisects the legs, so with the
inter-leg angle phi- (hip encoder) and the stance leg's angle to gravity beta = theta- - slope
(an IMU on the leg), the slope is slope = phi-/2 - beta. Each strike gives one such measurement;
a scalar Kalman filter with a random-walk slope fuses them, and an innovation gate detects slope
changes: a measurement outside ``gate_sigma`` standard deviations restarts the filter from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from walker_ros.core.declared import check_fields, declared


@dataclass(frozen=True)
class SlopeEstimatorParams:
    initial_slope_rad: float = declared(
        0.0, "prior slope (> 0 downhill)", unit="rad", range=(-0.3, 0.3)
    )
    initial_variance: float = declared(1e-2, "prior variance", unit="rad^2", range=(1e-14, 1.0))
    process_variance: float = declared(
        1e-8, "random-walk variance per step", unit="rad^2", range=(1e-16, 1.0)
    )
    measurement_variance: float = declared(
        1e-10,
        "variance of one strike measurement (``measurement_variance_for`` the sensor noise)",
        unit="rad^2",
        range=(1e-20, 1.0),
    )
    gate_sigma: float = declared(
        4.0, "innovation gate for slope changes", unit="std devs", range=(0.5, 100.0)
    )

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class SlopeEstimate:
    step: int  # strike (end of step) that produced it; -1 for the prior
    slope_rad: float
    variance: float
    measurement_rad: float
    change_detected: bool


def measurement_variance_for(sensor_noise_std_rad: float) -> float:
    """Variance of slope = phi-/2 - beta with independent angle noise of std sigma on both:
    (1/4 + 1) sigma^2, doubled for margin; 1e-10 rad^2 for a noise-free simulator."""
    if sensor_noise_std_rad <= 0.0:
        return 1e-10
    return 2.5 * sensor_noise_std_rad**2


def geometric_slope(phi_before_strike: float, stance_angle_to_gravity: float) -> float:
    """slope = phi-/2 - beta at a heel strike (beta: stance leg angle to gravity)."""
    return 0.5 * phi_before_strike - stance_angle_to_gravity


class SlopeEstimator:
    """Kalman filter with change detection over per-strike geometric measurements."""

    def __init__(self, params: SlopeEstimatorParams) -> None:
        self.params = params
        self.estimate = SlopeEstimate(
            -1, params.initial_slope_rad, params.initial_variance, math.nan, False
        )

    def update(
        self, step: int, phi_before_strike: float, stance_angle_to_gravity: float
    ) -> SlopeEstimate:
        p = self.params
        z = geometric_slope(phi_before_strike, stance_angle_to_gravity)
        x, var = self.estimate.slope_rad, self.estimate.variance + p.process_variance
        r = p.measurement_variance
        innovation = z - x
        s = var + r
        if innovation * innovation > p.gate_sigma * p.gate_sigma * s:
            self.estimate = SlopeEstimate(step, z, r, z, True)
        else:
            k = var / s
            self.estimate = SlopeEstimate(step, x + k * innovation, (1.0 - k) * var, z, False)
        return self.estimate

    def update_from_stance(self, step: int, slope_rad: float, variance: float) -> SlopeEstimate:
        """Fuse a measurement of the current stance's slope from its motion (``stance_speed``:
        the fit of theta'' = sin(theta - slope) over the half stance since the strike) with the
        estimate of that strike. Outside the gate (the strike's one geometric measurement let a
        slope change through) the estimate restarts from this measurement and the strike's,
        variance-weighted."""
        p = self.params
        x, var = self.estimate.slope_rad, self.estimate.variance
        innovation = slope_rad - x
        if innovation * innovation > p.gate_sigma * p.gate_sigma * (var + variance):
            z1, r1 = self.estimate.measurement_rad, p.measurement_variance
            if math.isnan(z1):
                new, new_var = slope_rad, variance
            else:
                w = r1 / (r1 + variance)
                new, new_var = (
                    slope_rad + (1.0 - w) * (z1 - slope_rad),
                    r1 * variance / (r1 + variance),
                )
            self.estimate = SlopeEstimate(step, new, new_var, slope_rad, True)
        else:
            k = var / (var + variance)
            self.estimate = SlopeEstimate(
                step, x + k * innovation, (1.0 - k) * var, self.estimate.measurement_rad, False
            )
        return self.estimate
