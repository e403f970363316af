"""One DCLF walker, fast: the closed-form stance motion instead of integration.

During stance theta'^2/2 + cos(theta - slope) is conserved and, with the exact swing control of
swing_control.py, the heel strike happens at the commanded angle; so a step of the controlled
walker is the closed-form map of eq. 16, and the DCLF law (eq. 12) is a scalar root of it. Here
that root is found by Newton's method from the reference gait's step angle with the analytic
derivative, safeguarded by a bracket, falling back to dclf.py's bracketing search when Newton
leaves the admissible range. Same law, same branch rule, same numbers as the integrated loop
(tested to 1e-9), some thousand times faster: this is what ``make bench`` times against an
event-driven ``solve_ivp`` loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from walker_ros.core.dclf import DclfParams, dclf_step_command, target_velocity


def _map_and_slope(td: float, phi: float, slope: float) -> tuple[float, float]:
    """theta'_{k+1}(phi) of eq. 16 and d theta'_{k+1} / d phi (push-off 0); nan outside."""
    c0 = math.cos(slope)
    a2 = td * td + 2.0 * (c0 - math.cos(0.5 * phi - slope))
    if a2 <= 0.0:
        return math.nan, math.nan
    a = math.sqrt(a2)
    da = math.sin(0.5 * phi - slope) * 0.5 / a  # d a / d phi
    cp, sp = math.cos(phi), math.sin(phi)
    tdp = -a * cp
    dtdp = -da * cp + a * sp
    if tdp >= 0.0:
        return math.nan, math.nan
    b2 = tdp * tdp - 2.0 * (c0 - math.cos(0.5 * phi + slope))
    if b2 <= 0.0:
        return math.nan, math.nan
    b = math.sqrt(b2)
    db = (tdp * dtdp - math.sin(0.5 * phi + slope) * 0.5) / b
    return -b, -db


def step_angle(
    td: float, target: float, slope: float, phi_ref: float, p: DclfParams
) -> float | None:
    """Newton on eq. 16 = target from phi_ref; None if it does not converge within the limits."""
    phi = min(max(phi_ref, p.phi_min_rad), p.phi_max_rad)
    for _ in range(30):
        f, df = _map_and_slope(td, phi, slope)
        if math.isnan(f) or df == 0.0:
            return None
        step = (f - target) / df
        phi -= step
        if not p.phi_min_rad <= phi <= p.phi_max_rad:
            return None
        if abs(step) < 1e-15:
            return phi
    return phi if abs(_map_and_slope(td, phi, slope)[0] - target) < 1e-13 else None


@dataclass(frozen=True)
class FastRun:
    theta_dot_mid: list[float]
    phi_strike: list[float]
    fell: bool


def walk(
    theta_dot_0: float,
    theta_dot_ref: float,
    phi_ref: float,
    slope: float,
    lambda_: float,
    steps: int,
    impulse_at_0: float = 0.0,
    params: DclfParams | None = None,
) -> FastRun:
    """The batch scenario of batch.walk_downhill for one walker, in scalar arithmetic."""
    p = params or DclfParams(lambda_=lambda_)
    td = theta_dot_0 - impulse_at_0 * math.cos(slope)
    out: list[float] = [td]
    phis: list[float] = []
    for k in range(steps):
        if not (td < 0.0 and td * td < math.cos(slope)):
            return FastRun(out, phis, True)
        target = target_velocity(td, theta_dot_ref, lambda_)
        phi = step_angle(td, target, slope, phi_ref, p)
        if phi is None:  # far from the reference branch, or saturated: the full law
            phi = dclf_step_command(k, td, theta_dot_ref, slope, phi_ref, p).phi_strike
        a2 = td * td + 2.0 * (math.cos(slope) - math.cos(0.5 * phi - slope))
        nxt, _ = _map_and_slope(td, phi, slope)
        if not (0.0 < a2 < math.cos(0.5 * phi - slope)) or math.isnan(nxt):
            return FastRun(out, phis, True)
        td = nxt
        out.append(td)
        phis.append(phi)
    return FastRun(out, phis, False)
