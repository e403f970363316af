"""What the robot measures, with optional Gaussian noise from a seeded generator.

The simulator publishes measured joint states and strike measurements through this model, in the
same order in the ROS ``sim_node`` and in the in-process loop, so both draw the same noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from walker_ros.core.dynamics.state import WalkerState

VELOCITY_NOISE_FACTOR = 10.0  # rate noise std per angle noise std (rad/s per rad, dimensionless)


class SensorModel:
    def __init__(self, noise_std_rad: float = 0.0, seed: int = 0) -> None:
        if noise_std_rad < 0.0:
            raise ValueError("sensor noise must be >= 0")
        self.noise_std_rad = noise_std_rad
        self._rng = np.random.default_rng(seed)

    def _n(self, k: int) -> list[float]:
        if self.noise_std_rad == 0.0:
            return [0.0] * k
        return [float(x) for x in self._rng.normal(0.0, self.noise_std_rad, k)]

    def joint_state(self, s: WalkerState) -> WalkerState:
        """Measured (theta, theta', phi, phi'): angle noise std sigma, velocity noise 10 sigma."""
        if self.noise_std_rad == 0.0:
            return s
        n = self._n(4)
        return WalkerState(
            s.theta + n[0],
            s.theta_dot + VELOCITY_NOISE_FACTOR * n[1],
            s.phi + n[2],
            s.phi_dot + VELOCITY_NOISE_FACTOR * n[3],
        )

    def strike(self, before: WalkerState, slope_rad: float) -> tuple[float, float]:
        """(hip angle phi-, stance leg angle to gravity theta- - slope) at a heel strike."""
        n = self._n(2)
        return before.phi + n[0], before.theta - slope_rad + n[1]

    def contact(self, before: WalkerState, slope_rad: float) -> tuple[float, float, float]:
        """At a contact (both feet down, before the impact): the strike's (phi-, theta- - slope)
        and the stance-leg rate theta'- (velocity noise 10 sigma, as in ``joint_state``)."""
        n = self._n(3)
        return (
            before.phi + n[0],
            before.theta - slope_rad + n[1],
            before.theta_dot + VELOCITY_NOISE_FACTOR * n[2],
        )


#: The robot's swing-foot mass m (kg): the hip torque's unit m g l in N m. ``sim_node`` and
#: ``swing_controller_node`` take it as ``foot_mass_kg``, the report reads the run's value.
DEFAULT_FOOT_MASS_KG = 0.01


@dataclass(frozen=True)
class SiJoints:
    """The joint state in SI units, as ``sensor_msgs/JointState`` carries it (REP 103: rad,
    rad/s, N m), and back.

    The core's rates are in units of sqrt(g/l) and its hip torque in m g l (m the swing-foot
    mass). The simulator publishes ``rad/s = rate * sqrt(g/l)`` and ``N m = tau * m g l``; the
    swing controller divides the rates by the same factor. That round trip is not always exact in
    floating point (a last-bit change), so the in-process loop hands its swing controller the
    state as read back too (``as_read``), and its simulator the torque as converted back
    (``as_applied``): ``walker_sim`` and the stack stay bit-identical."""

    rate_per_unit: float  # rad/s per dimensionless rate: sqrt(g / l)
    torque_per_unit: float = 1.0  # N m per dimensionless hip torque: m g l

    @classmethod
    def of_robot(cls, leg_length_m: float, gravity_m_s2: float, foot_mass_kg: float) -> SiJoints:
        return cls(
            math.sqrt(gravity_m_s2 / leg_length_m), foot_mass_kg * gravity_m_s2 * leg_length_m
        )

    def rates_to_si(self, theta_dot: float, phi_dot: float) -> tuple[float, float]:
        return theta_dot * self.rate_per_unit, phi_dot * self.rate_per_unit

    def rates_from_si(self, theta_dot_rad_s: float, phi_dot_rad_s: float) -> tuple[float, float]:
        return theta_dot_rad_s / self.rate_per_unit, phi_dot_rad_s / self.rate_per_unit

    def torque_to_si(self, tau: float) -> float:
        return tau * self.torque_per_unit

    def torque_from_si(self, effort_n_m: float) -> float:
        return effort_n_m / self.torque_per_unit

    def as_applied(self, tau: float) -> float:
        """The torque the simulator applies when ``tau`` is sent in N m (``HipTorque.effort``)
        and divided back by the same factor."""
        return self.torque_from_si(self.torque_to_si(tau))

    def as_read(self, s: WalkerState) -> WalkerState:
        """The state a controller reads back from the SI joint state of ``s``."""
        thd, phd = self.rates_from_si(*self.rates_to_si(s.theta_dot, s.phi_dot))
        return WalkerState(s.theta, thd, s.phi, phd)
