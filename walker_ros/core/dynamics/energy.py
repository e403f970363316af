"""Energy bookkeeping: actuator work (positive, negative, absolute) and cost of transport.

Units: push-off work in M g l (the push-off impulse P, in M sqrt(g l), acts along the trailing
leg, perpendicular to the hip velocity, so it does work P^2/2 >= 0: the push-off never does
negative work); hip work in m g l (the hip torque moves the swing leg, whose foot mass m is
infinitesimal in the model). The hip's power is -tau phi' (eq. 4: tau enters phi'' with a minus
sign), so over a step the hip does positive work W+ = integral of max(-tau phi', 0) dt and
negative work W- = integral of min(-tau phi', 0) dt (<= 0, braking the swing leg); the absolute
work |W| = W+ - W- is what an actuator that cannot regenerate pays.

Cost of transport, as the locomotion literature defines it: positive mechanical work per weight
and distance, CoT = W+ / (M g d) (e.g. Collins, Ruina, Tedrake, Wisse 2005, "mechanical cost of
transport"), here (push_off_work + foot_mass_ratio * hip_work_positive) / distance with distance
in leg lengths; the same with the absolute work is the second column (``cot_abs``).
"""

from __future__ import annotations

import numpy as np

from walker_ros.core.dynamics.jit import njit


def push_off_work(push_off: float) -> float:
    return 0.5 * push_off * push_off


def hip_work_tick(tau: float, phi_start: float, phi_end: float) -> float:
    """|Net work| of a torque held over a tick: hip power is -tau phi', so
    W = -tau (phi1 - phi0)."""
    return abs(tau * (phi_end - phi_start))


def hip_work_parts(tau: float, phi_start: float, phis: np.ndarray | None) -> tuple[float, float]:
    """(W+, W-) of a torque ``tau`` held while phi goes from ``phi_start`` through the sub-step
    samples ``phis``: each sub-step's work -tau (phi_{i+1} - phi_i) is counted in W+ when
    positive and in W- (<= 0) when negative. The torque is constant, so the split is exact
    wherever phi' keeps its sign over a sub-step (it changes sign twice a step)."""
    if phis is None or len(phis) == 0 or tau == 0.0:
        return 0.0, 0.0
    w = -tau * np.diff(np.concatenate(([phi_start], phis)))
    return float(w[w > 0.0].sum()), float(w[w < 0.0].sum())


#: longest sample run summed compiled: numpy sums up to 128 numbers in one block of eight partial
#: sums, and splits longer runs recursively (which numba's cache cannot hold); those go to numpy
_SHORT = 128


@njit(cache=True, nogil=True)
def _block_sum(a: np.ndarray, n: int) -> float:
    """numpy's sum of a[:n] for n <= 128, in numpy's order (sequential below 8 numbers, else eight
    partial sums), so that the compiled split gives ``hip_work_parts``' numbers bit for bit."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[i]
        return res
    r = a[:8].copy()
    i = 8
    while i < n - (n % 8):
        for j in range(8):
            r[j] += a[i + j]
        i += 8
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        res += a[i]
        i += 1
    return res


@njit(cache=True, nogil=True)
def _split_short(tau: float, phi_start: float, trace: np.ndarray, phi_end: float):
    n = trace.shape[0] + 1
    pos = np.empty(n)
    neg = np.empty(n)
    n_pos = n_neg = 0
    prev = phi_start
    for i in range(n):
        phi = trace[i, 3] if i < n - 1 else phi_end
        w = -tau * (phi - prev)
        prev = phi
        if w > 0.0:
            pos[n_pos] = w
            n_pos += 1
        elif w < 0.0:
            neg[n_neg] = w
            n_neg += 1
    return _block_sum(pos, n_pos), _block_sum(neg, n_neg)


def hip_work_parts_of_trace(
    tau: float, phi_start: float, trace: np.ndarray, phi_end: float
) -> tuple[float, float]:
    """``hip_work_parts`` of the samples ``trace[:, 3]`` (an integrator trace) then ``phi_end``,
    compiled for the simulator's every tick (up to 127 sub-steps a tick): the same numbers bit
    for bit."""
    if tau == 0.0:
        return 0.0, 0.0
    if trace.shape[0] + 1 > _SHORT:
        return hip_work_parts(tau, phi_start, np.append(trace[:, 3], phi_end))
    return _split_short(tau, phi_start, trace, phi_end)


def cost_of_transport(
    push_off_work_total: float, hip_work_total: float, distance: float, foot_mass_ratio: float
) -> float:
    """(push-off work + m/M hip work) / distance; with the positive hip work this is the
    literature's CoT (``cot_positive``), with the absolute hip work ``cot_abs``."""
    if distance <= 0.0:
        return float("nan")
    return (push_off_work_total + foot_mass_ratio * hip_work_total) / distance
