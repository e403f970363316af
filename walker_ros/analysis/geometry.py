"""The walk in the world from a run's rows and ticks: foot positions, poses, swing-foot height."""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from walker_ros.analysis.run_data import RunData
from walker_ros.core.dynamics.kinematics import Point, Pose, pose
from walker_ros.core.dynamics.state import WalkerState


def stance_slopes(run: RunData) -> list[float]:
    """Slope of stance j (the stance ended by strike j); the last entry is the current stance."""
    slopes = [r.slope_true for r in run.rows]
    return slopes if slopes else [0.0]


def foot_positions(run: RunData) -> list[Point]:
    """World position of the stance foot of stance 0, 1, ... (one more than strikes)."""
    slopes = stance_slopes(run)
    feet = [Point(0.0, 0.0)]
    for j, r in enumerate(run.rows):
        if math.isnan(r.phi_strike):
            break
        before = WalkerState(0.5 * r.phi_strike, 0.0, r.phi_strike, 0.0)
        feet.append(pose(feet[-1], before, slopes[min(j, len(slopes) - 1)]).swing_foot)
    return feet


def stance_index(run: RunData) -> np.ndarray:
    """For every tick, how many heel strikes happened before it."""
    assert run.ticks is not None
    strikes = np.array([r.strike_time for r in run.rows if not math.isnan(r.strike_time)])
    return np.searchsorted(strikes, run.ticks.time, side="right")


def tick_poses(run: RunData, every: int = 1, at: Iterable[int] | None = None) -> list[Pose]:
    """The walker's pose at every ``every``-th tick, or at the ticks ``at`` (indices into
    ``run.ticks``) only: a figure of a few poses need not place the other hundred thousand."""
    assert run.ticks is not None
    feet = foot_positions(run)
    slopes = stance_slopes(run)
    idx = stance_index(run)
    out = []
    t = run.ticks
    for i in range(0, len(t), every) if at is None else at:
        j = min(int(idx[i]), len(feet) - 1)
        s = WalkerState(float(t.theta[i]), float(t.theta_dot[i]), float(t.phi[i]), 0.0)
        out.append(pose(feet[j], s, slopes[min(j, len(slopes) - 1)]))
    return out
