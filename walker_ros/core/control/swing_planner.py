"""Swing-leg trajectory from mid-stance to heel strike (paper sec. 3.3).

A cubic in time takes the inter-leg angle from its mid-stance value (phi_0, phi'_0) to the commanded
strike angle phi_k- with phi' = 0 at the planned strike time t_mid2strike (eq. 17), and holds it
after that. The plan does not look at the stance motion: the swing foot can dip below the ground
line before the planned strike (the paper's Fig. 13 shows such dips; the simulator reports the
least clearance of every step).
"""

from __future__ import annotations

from dataclasses import dataclass

from walker_ros.core.gait.step_map import time_mid_to_strike


@dataclass(frozen=True)
class SwingPlan:
    step: int
    phi_0: float
    phi_dot_0: float
    phi_strike: float
    duration: float  # planned time from mid-stance to strike
    c2: float
    c3: float
    theta_dot_mid: float
    slope_rad: float  # slope the plan was made for (the estimate)

    def band_end(self) -> None:
        """The cubic plans no valley pass (``SwingReference``)."""
        return None

    def reference(
        self, t: float, theta: float = 0.0, theta_dot: float = 0.0
    ) -> tuple[float, float, float]:
        """(phi_des, phi_dot_des, phi_ddot_des) at time ``t`` after mid-stance (a function of time
        only: the stance state is not used)."""
        if t >= self.duration:
            return self.phi_strike, 0.0, 0.0
        t = max(t, 0.0)
        phi = self.phi_0 + self.phi_dot_0 * t + self.c2 * t * t + self.c3 * t * t * t
        phi_dot = self.phi_dot_0 + 2.0 * self.c2 * t + 3.0 * self.c3 * t * t
        return phi, phi_dot, 2.0 * self.c2 + 6.0 * self.c3 * t


def plan_swing(
    step: int,
    phi_0: float,
    phi_dot_0: float,
    phi_strike: float,
    theta_dot_mid: float,
    slope_rad: float,
) -> SwingPlan:
    """Cubic from (phi_0, phi'_0) at mid-stance to (phi_strike, 0) at t_mid2strike (eq. 17)."""
    duration = time_mid_to_strike(theta_dot_mid, phi_strike, slope_rad)
    if not duration > 0.0:
        raise ValueError("the stance leg does not reach the commanded strike angle")
    d = phi_strike - phi_0
    c2 = (3.0 * d - 2.0 * phi_dot_0 * duration) / duration**2
    c3 = (-2.0 * d + phi_dot_0 * duration) / duration**3
    return SwingPlan(step, phi_0, phi_dot_0, phi_strike, duration, c2, c3, theta_dot_mid, slope_rad)
