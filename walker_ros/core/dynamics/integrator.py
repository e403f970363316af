"""Integration of the swing phase (eq. 4) up to a time or an event, on the kernel of ``kernel.py``.

The events are the guards of ``guards.py`` (by code). Hip torque is constant over a call
(zero-order hold of one control tick).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from walker_ros.core.dynamics import kernel
from walker_ros.core.dynamics.guards import NONE, Event
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.core.dynamics.substep import DEFAULT_MAX_SUBSTEP


class SegmentResult(NamedTuple):
    """Outcome of integrating up to a time or an event; ``trace`` holds the rows (elapsed, theta,
    theta_dot, phi, phi_dot) after every completed sub-step when they were asked for."""

    state: WalkerState
    elapsed: float
    event: str | None
    trace: np.ndarray | None = None


@lru_cache(maxsize=256)
def _kernel_args(events: tuple[Event, ...]) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The kernel's (codes, directions) for ``events``."""
    if not events:
        return (NONE,), (1,)
    return tuple(ev.code for ev in events), tuple(ev.direction for ev in events)


def integrate(
    state: WalkerState,
    duration: float,
    slope_rad: float,
    tau: float,
    events: tuple[Event, ...] = (),
    max_substep: float = DEFAULT_MAX_SUBSTEP,
    observer: Callable[[float, WalkerState], None] | None = None,
    record: bool = False,
) -> SegmentResult:
    """Integrate eq. 4 for ``duration`` or until the first event, whichever comes first.

    With ``record`` the result carries the sub-step trace; ``observer(elapsed, state)``, when
    given, sees the state at every sub-step end."""
    if duration <= 0.0:
        return SegmentResult(state, 0.0, None, np.empty((0, 5)) if record else None)
    codes, dirs = _kernel_args(events)
    th, thd, ph, phd, elapsed, hit, trace = kernel.integrate(
        *state, duration, slope_rad, tau, codes, dirs, max_substep, record or observer is not None
    )
    if observer is not None:
        for e, r_th, r_thd, r_ph, r_phd in trace.tolist():
            observer(e, WalkerState(r_th, r_thd, r_ph, r_phd))
    name = events[hit].name if hit >= 0 else None
    return SegmentResult(WalkerState(th, thd, ph, phd), elapsed, name, trace if record else None)
