"""One DCLF walker, fast: the closed-form stance motion instead of integration.

During stance theta'^2/2 + cos(theta - slope) is conserved and, with the exact swing control of
swing_control.py, the heel strike happens at the commanded angle; so a step of the controlled walker
is the closed-form map of eq. 16, and the DCLF law (eq. 13) is a scalar root of it. Here that root
is found by the law's fast path (``dclf.newton_step_angle``: Newton's method from the reference
gait's step angle with the analytic derivative), falling back to its bracketing search when Newton
leaves the admissible range. Same law, same branch rule, same numbers as the integrated loop (tested
to 1e-9), some thousand times faster: this is what ``make bench`` times against an event-driven
``solve_ivp`` loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from walker_ros.core.control.dclf import (
    DclfParams,
    dclf_step_command,
    newton_step_angle,
    target_velocity,
)
from walker_ros.core.gait.step_map import next_theta_dot_mid_and_slope, strike_admissible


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
    lambda_: float | None,
    steps: int,
    impulse_at_0: float = 0.0,
    params: DclfParams | None = None,
) -> FastRun:
    """The batch scenario of batch.walk_downhill for one walker, in scalar arithmetic.

    The rate has one source: ``lambda_`` if given (it replaces ``params.lambda_``), else
    ``params.lambda_``; the Newton path and the full law both use it."""
    if params is None:
        p = DclfParams() if lambda_ is None else DclfParams(lambda_=lambda_)
    elif lambda_ is not None and lambda_ != params.lambda_:
        p = replace(params, lambda_=lambda_)
    else:
        p = params
    td = theta_dot_0 - impulse_at_0 * math.cos(slope)
    out: list[float] = [td]
    phis: list[float] = []
    for k in range(steps):
        if not (td < 0.0 and td * td < math.cos(slope)):
            return FastRun(out, phis, True)
        target = target_velocity(td, theta_dot_ref, p.lambda_)
        phi = newton_step_angle(td, target, slope, phi_ref, p)
        if phi is None:  # far from the reference branch, or saturated: the full law
            phi = dclf_step_command(k, td, theta_dot_ref, slope, phi_ref, p).phi_strike
        nxt, _ = next_theta_dot_mid_and_slope(td, phi, slope)
        if not strike_admissible(td, phi, slope) or math.isnan(nxt):
            return FastRun(out, phis, True)
        td = nxt
        out.append(td)
        phis.append(phi)
    return FastRun(out, phis, False)
