"""The stance leg's speed and the slope from all the angle samples of a half stance (for noisy
sensors), instead of one velocity sample.

With the swing-leg mass -> 0 the stance leg is a pendulum that does not see the swing leg
(eq. 4): theta'' = sin(theta - slope) = cos(slope) sin(theta) - sin(slope) cos(theta). Integrated
twice from the first sample (time t_0) of a half stance:

    theta(t) = theta_0 + v_0 (t - t_0) + cos(slope) S(t) - sin(slope) C(t),

with S, C the double integrals of sin(theta), cos(theta) over the motion itself. The forcing is
evaluated on the measured angles (their noise is averaged by the double integral), so the model is
linear in (theta_0, v_0, sin(slope)): a least-squares fit over the angle samples (std sigma each)
gives the slope and the speed at any time of the half stance,
theta'(t) = v_0 + cos(slope) int sin(theta) - sin(slope) int cos(theta), with their variances
(sigma^2 (A^T A)^-1). The joint encoders measure angles ten times more precisely than rates
(sensors.py), and a half stance has about a hundred control ticks, so this is far more precise
than the one velocity sample at mid-stance or at the contact.

A push at the instant of the sample (a hip impulse at mid-stance) changes the speed after the
samples, so the fit is fused with the direct velocity sample like one Kalman step: weighted by the
two variances, and when the sample differs from the fit by more than ``gate_sigma`` combined
standard deviations the sample alone is taken (a disturbance happened). Without noise the
sample's variance is 0 and the result is the sample exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class StanceFit:
    theta_dot: float  # theta' at the time asked for
    theta_dot_variance: float
    slope_rad: float
    slope_variance: float
    samples: int


@dataclass
class HalfStanceSamples:
    angle_noise_std: float  # std of one measured theta sample (rad)
    min_samples: int = 12
    _t: list[float] = field(default_factory=list)
    _theta: list[float] = field(default_factory=list)

    def reset(self) -> None:
        self._t.clear()
        self._theta.clear()

    def add(self, time: float, theta: float) -> None:
        self._t.append(time)
        self._theta.append(theta)

    @property
    def samples(self) -> int:
        return len(self._t)

    def fit(self, t_eval: float, slope_guess_rad: float) -> StanceFit | None:
        """The least-squares fit of the module docstring; None with too few samples or a
        degenerate fit. ``slope_guess_rad`` gives cos(slope) (a second-order term)."""
        n = len(self._t)
        if n < self.min_samples or not self.angle_noise_std > 0.0:
            return None
        t = np.asarray(self._t) - self._t[0]
        th = np.asarray(self._theta)
        dt = np.diff(t)
        s, c = np.sin(th), np.cos(th)
        # first and second cumulative integrals (trapezoid) of sin(theta), cos(theta)
        i_s = np.concatenate(([0.0], np.cumsum(0.5 * dt * (s[1:] + s[:-1]))))
        i_c = np.concatenate(([0.0], np.cumsum(0.5 * dt * (c[1:] + c[:-1]))))
        ii_s = np.concatenate(([0.0], np.cumsum(0.5 * dt * (i_s[1:] + i_s[:-1]))))
        ii_c = np.concatenate(([0.0], np.cumsum(0.5 * dt * (i_c[1:] + i_c[:-1]))))
        cos_g = math.cos(slope_guess_rad)
        a = np.column_stack((np.ones(n), t, -ii_c))
        y = th - cos_g * ii_s
        ata = a.T @ a
        try:
            cov = np.linalg.inv(ata) * self.angle_noise_std**2
        except np.linalg.LinAlgError:
            return None
        x = np.linalg.solve(ata, a.T @ y)
        g = float(x[2])
        if not abs(g) < 0.5:
            return None
        # to t_eval: the last sample's forcing held over the rest (a fraction of a tick)
        rest = (t_eval - self._t[0]) - t[-1]
        int_s = i_s[-1] + rest * s[-1]
        int_c = i_c[-1] + rest * c[-1]
        theta_dot = float(x[1] + cos_g * int_s - g * int_c)
        jac = np.array([0.0, 1.0, -int_c])
        return StanceFit(
            theta_dot,
            float(jac @ cov @ jac),
            math.asin(g),
            float(cov[2, 2]) / (1.0 - g * g),
            n,
        )


def fuse(fit: StanceFit | None, measured: float, measured_variance: float, gate_sigma: float):
    """The speed from a fit and the direct sample: their variance-weighted mean, or the sample
    alone when they differ by more than ``gate_sigma`` combined standard deviations (a push) or
    there is no fit or no noise."""
    if fit is None or not measured_variance > 0.0:
        return measured
    p, r = fit.theta_dot_variance, measured_variance
    innovation = measured - fit.theta_dot
    if innovation * innovation > gate_sigma * gate_sigma * (p + r):
        return measured
    return fit.theta_dot + p / (p + r) * innovation
