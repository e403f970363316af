"""The hybrid-dynamics simulator of the simplest walker, advanced one control tick at a time.

One step k runs from mid-stance k (theta = 0) through the heel strike to mid-stance k + 1. The
simulator integrates eq. 4 with the hip torque of the current tick held constant, applies the heel
strike (eq. 6-8) with the commanded push-off when the swing foot reaches the ground, watches the
admissible region (eq. 9) and stops at every mid-stance so that the controller can choose the next
step. Both the ROS ``sim_node`` and the in-process ``closed_loop`` drive this class.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from walker_ros.core.dynamics import guards
from walker_ros.core.dynamics.energy import hip_work_parts_of_trace
from walker_ros.core.dynamics.guards import Event, admissibility_margin, watch
from walker_ros.core.dynamics.impact import heel_strike, hip_impulse
from walker_ros.core.dynamics.integrator import DEFAULT_MAX_SUBSTEP, integrate
from walker_ros.core.dynamics.kinematics import (
    foot_height_over_ground,
    max_dip_ahead,
    min_clearance_ahead,
)
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.core.dynamics.terrain import SlopeProfile

_NO_TRACE = np.empty((0, 5))  # an integration that recorded no sub-step


class Phase(Enum):
    TO_MID_STANCE = "to_mid_stance"  # after a heel strike, before theta reaches 0
    TO_STRIKE = "to_strike"  # after mid-stance, before the swing foot lands
    AT_CONTACT = "at_contact"  # the swing foot touches the ground; the impact waits for a push-off


class FallReason(Enum):
    FELL_BACKWARD = "fell_backward"  # theta' reached 0: the walker stops and falls back (eq. 9)
    FLIGHT = "flight"  # theta'^2 > cos(theta - slope): the stance foot leaves the ground (eq. 9)
    NO_HEEL_STRIKE = "no_heel_strike"  # the hip reached the ground without a heel strike


@dataclass(frozen=True)
class MidStanceEvent:
    step: int
    time: float
    state: WalkerState
    slope_rad: float
    impulse_applied: float  # horizontal hip impulse applied at this mid-stance (0 if none)


@dataclass(frozen=True)
class FootStrikeEvent:
    step: int  # the step this strike ends
    time: float
    before: WalkerState
    after: WalkerState  # in the slope frame of the new stance (see new_slope_rad)
    push_off: float
    slope_rad: float  # slope the strike happened on
    new_slope_rad: float  # slope of the next stance
    min_foot_clearance: float  # see WalkerSimulator docs; nan if the foot never passed ahead
    max_foot_dip: float = 0.0  # see WalkerSimulator docs; 0 if the foot never was below ahead
    min_foot_height: float = math.nan  # see WalkerSimulator docs
    vertex_rad: float = 0.0  # corner at the stance foot of that swing (its slope minus the last)


@dataclass(frozen=True)
class ContactEvent:
    """The swing foot has touched the ground (``pause_at_contact``): both feet are on the ground
    and the impact (eq. 6-8) has not happened yet; ``resolve_contact(push_off)`` applies it."""

    step: int  # the step this strike ends
    time: float
    before: WalkerState  # just before the impact, in the slope frame of the strike
    slope_rad: float  # slope the strike happens on (under both feet)
    push_off: float  # the push-off the mid-stance command gave (the fallback)


@dataclass(frozen=True)
class FallEvent:
    step: int
    time: float
    state: WalkerState
    reason: FallReason


SimEvent = MidStanceEvent | ContactEvent | FootStrikeEvent | FallEvent


class TraceBuffer:
    """The sub-step samples of one part of a swing, tick after tick, in one growing array.

    The strike reads the whole swing's samples (its clearance, its deepest point). Kept as a
    list of one small array per tick, that read was a concatenation of ~250 arrays at 200 Hz,
    ~1,200 at 1 kHz: 1-3 ms inside the strike's tick, which made the tick after every strike
    late in realtime mode at 1 kHz. Appending into one array (doubled when full) costs a copy
    of the tick's rows; the read is a slice. The same samples in the same order: the minima
    are the same floats."""

    __slots__ = ("_data", "_n")

    def __init__(self, capacity: int = 1024, columns: int = 5) -> None:
        self._data = np.empty((capacity, columns))
        self._n = 0

    def __len__(self) -> int:
        return self._n

    def append(self, trace: np.ndarray, time_offset: float | None = None) -> None:
        """Add ``trace``'s rows; with ``time_offset``, column 0 (time since the segment's start)
        becomes the sample's time, ``time_offset + elapsed``."""
        k = len(trace)
        n = self._n
        if n + k > len(self._data):
            grown = np.empty((max(2 * len(self._data), n + k), self._data.shape[1]))
            grown[:n] = self._data[:n]
            self._data = grown
        block = self._data[n : n + k]
        block[:] = trace
        if time_offset is not None:
            block[:, 0] = time_offset + trace[:, 0]
        self._n = n + k

    def rows(self) -> np.ndarray:
        """The samples so far (a view: valid until the next ``append`` or ``clear``)."""
        return self._data[: self._n]

    def clear(self) -> None:
        self._n = 0


@dataclass
class WalkerSimulator:
    """Hybrid simulator state and stepping.

    ``min_foot_clearance`` of a step is the least swing-foot height (leg lengths) over the middle
    90 % of the time during which the swing foot is ahead of the stance foot and above the ground
    (phi < 0 and phi < 2 theta after mid-stance). The height is zero at both ends of that interval
    (the end of the mid-stance scuffing, which the model ignores, and the strike), so 5 % of the
    interval at each end is left out. A foot that dips to the ground earlier makes the strike happen
    early, at an angle other than the commanded one (``phi_strike`` vs ``phi_command``).

    ``max_foot_dip`` is the greatest depth of the swing foot below the ground line while it is
    ahead of the stance foot but has not yet come out above the ground (phi < 0, phi > 2 theta):
    the interval the clearance leaves out (``kinematics.max_dip_ahead``; the paper's Fig. 13).
    The model lets the foot pass there (like the mid-stance scuffing); 0 if it never is below.

    ``min_foot_height`` is the least swing-foot height above the ground (leg lengths) over the
    whole swing, from the previous strike (or the start) to this strike, at every integrator
    sub-step: negative where the foot went below the ground anywhere, behind or ahead, before or
    after mid-stance (about -1e-16 from rounding at the strike and the start, where it is zero).
    The ground behind the stance foot is the previous stance's slope, ahead of it this stance's
    (``kinematics.foot_height_over_ground``; the slope changes at the stance foot).

    With ``pause_at_contact`` the simulator stops when the swing foot touches the ground and
    reports a ``ContactEvent`` (phase ``AT_CONTACT``); ``resolve_contact(push_off)`` then applies
    the impact with that push-off, and the rest of that control tick runs with zero hip torque,
    exactly as when the impact is applied at once (the integration is cut at the same instant).
    """

    state: WalkerState
    terrain: SlopeProfile
    time: float = 0.0
    step: int = 0
    phase: Phase = Phase.TO_STRIKE
    push_off: float = 0.0
    max_substep: float = DEFAULT_MAX_SUBSTEP
    fallen: FallEvent | None = None
    pending_step_impulses: dict[int, float] = field(default_factory=dict)
    pending_timed_impulses: list[tuple[float, float]] = field(default_factory=list)
    # sub-step samples of the swing so far this step (column 0: the sample's time) ...
    _swing_traces: TraceBuffer = field(default_factory=lambda: TraceBuffer())
    # ... and of the swing from the last strike to mid-stance (for min_foot_height)
    _approach_traces: TraceBuffer = field(default_factory=lambda: TraceBuffer())
    vertex_rad: float = 0.0  # slope change at the stance foot (this stance's minus the last)
    hip_work_step: float = 0.0  # |hip work| since the last mid-stance (m g l), see energy.py
    last_step_hip_work: float = 0.0  # |hip work| of the step that ended at the last mid-stance
    hip_work_positive_step: float = 0.0  # its positive part W+ (>= 0) since the last mid-stance
    hip_work_negative_step: float = 0.0  # its negative part W- (<= 0)
    last_step_hip_work_positive: float = 0.0  # W+ of the step that ended at the last mid-stance
    last_step_hip_work_negative: float = 0.0  # W- of that step
    _events_cache: tuple | None = field(default=None, repr=False, compare=False)
    pause_at_contact: bool = False
    _torque_ended_until: float = -math.inf  # after a paused impact: zero torque up to this time

    @property
    def slope_rad(self) -> float:
        """Slope under the current stance foot (that of the coming mid-stance after a strike)."""
        if self.phase is Phase.TO_MID_STANCE:
            return self.terrain.slope_at_step(self.step + 1)
        return self.terrain.slope_at_step(self.step)

    @classmethod
    def at_mid_stance(
        cls,
        theta_dot: float,
        phi: float,
        phi_dot: float,
        terrain: SlopeProfile,
        max_substep: float = DEFAULT_MAX_SUBSTEP,
    ) -> WalkerSimulator:
        """A walker at mid-stance of step 0 (theta = 0). Call ``start()`` to get its event."""
        return cls(
            state=WalkerState(0.0, theta_dot, phi, phi_dot),
            terrain=terrain,
            phase=Phase.TO_STRIKE,
            max_substep=max_substep,
        )

    def restart_at_mid_stance(
        self, step: int, time: float, theta_dot: float, phi: float, phi_dot: float
    ) -> None:
        """Start again (after a fall) at mid-stance ``step`` at ``time`` with that swing state: the
        walker is put back upright; disturbances scheduled for later steps are kept, timed ones
        are dropped. Call ``start()`` to get the mid-stance event."""
        self.state = WalkerState(0.0, theta_dot, phi, phi_dot)
        self.step = step
        self.time = time
        self.phase = Phase.TO_STRIKE
        self.push_off = 0.0
        self.fallen = None
        self.pending_timed_impulses = []
        self._swing_traces.clear()
        self._approach_traces.clear()
        self.vertex_rad = 0.0
        self.hip_work_step = 0.0
        self.last_step_hip_work = 0.0
        self.hip_work_positive_step = self.hip_work_negative_step = 0.0
        self.last_step_hip_work_positive = self.last_step_hip_work_negative = 0.0
        self._events_cache = None
        self._torque_ended_until = -math.inf

    # -- disturbances ---------------------------------------------------------------------------
    def schedule_impulse_at_step(self, step: int, impulse: float) -> None:
        """Apply ``impulse`` at the mid-stance of ``step``, before that event is reported."""
        self.pending_step_impulses[step] = self.pending_step_impulses.get(step, 0.0) + impulse

    def schedule_impulse_at_time(self, time: float, impulse: float) -> None:
        self.pending_timed_impulses.append((time, impulse))
        self.pending_timed_impulses.sort()

    def apply_impulse_now(self, impulse: float) -> FallEvent | None:
        self.state = hip_impulse(self.state, impulse, self.slope_rad)
        return self._check_admissible()

    # -- stepping ---------------------------------------------------------------------------
    def start(self) -> list[SimEvent]:
        """Report the initial mid-stance (step 0), applying any impulse scheduled for it."""
        return self._mid_stance_reached()

    def advance_to(self, t_end: float, tau: float) -> list[SimEvent]:
        """Integrate up to time ``t_end`` with hip torque ``tau`` held constant.

        Stops early at a mid-stance (returned last; call again to finish the interval) or a fall.
        A heel strike inside the interval is applied with the current ``push_off`` and the rest of
        the interval runs with zero hip torque (the step's torque program ends at its strike).
        Without an event the simulator ends exactly at ``t_end``, so tick times never drift.
        """
        if self.fallen is not None:
            return [self.fallen]
        if self.phase is Phase.AT_CONTACT:
            raise RuntimeError("the simulator waits at a contact: call resolve_contact first")
        if self.time < self._torque_ended_until:
            tau = 0.0  # the rest of the tick in which a paused impact happened
        out: list[SimEvent] = []
        while self.time < t_end:
            seg_end = t_end
            timed = self.pending_timed_impulses
            if timed and timed[0][0] < seg_end:
                seg_end = max(timed[0][0], self.time)
            res = integrate(
                self.state,
                seg_end - self.time,
                self.slope_rad,
                tau,
                self._events(),
                self.max_substep,
                record=True,
            )
            trace = res.trace
            if trace is not None and len(trace):
                if self.phase is Phase.TO_STRIKE:
                    self._swing_traces.append(trace, self.time)
                else:
                    self._approach_traces.append(trace)
            if tau != 0.0:  # hip power -tau phi' over each sub-step (energy.py)
                w_pos, w_neg = hip_work_parts_of_trace(
                    tau, self.state.phi, trace if trace is not None else _NO_TRACE, res.state.phi
                )
                self.hip_work_positive_step += w_pos
                self.hip_work_negative_step += w_neg
                self.hip_work_step += w_pos - w_neg
            self.state = res.state
            if res.event is None:
                self.time = seg_end
                if timed and timed[0][0] <= self.time:
                    _, impulse = timed.pop(0)
                    fall = self.apply_impulse_now(impulse)
                    if fall is not None:
                        out.append(fall)
                        return out
                continue
            self.time += res.elapsed
            if res.event == "mid_stance":
                self.step += 1
                out.extend(self._mid_stance_reached())
                return out
            if res.event == "strike":
                if self.pause_at_contact:
                    self.phase = Phase.AT_CONTACT
                    self._torque_ended_until = t_end
                    out.append(
                        ContactEvent(
                            self.step, self.time, self.state, self.slope_rad, self.push_off
                        )
                    )
                    return out
                out.append(self._strike())
                fall = self._check_admissible()
                if fall is not None:
                    out.append(fall)
                    return out
                tau = 0.0
                continue
            out.append(self._fall(FallReason(res.event)))
            return out
        return out

    def resolve_contact(self, push_off: float) -> list[SimEvent]:
        """Apply the impact of the reported contact with ``push_off`` (eq. 6-8); returns the
        ``FootStrikeEvent`` and, if the walker is then outside the admissible region, the fall."""
        if self.phase is not Phase.AT_CONTACT:
            raise RuntimeError("no contact is waiting for its push-off")
        self.phase = Phase.TO_STRIKE
        self.push_off = push_off
        out: list[SimEvent] = [self._strike()]
        fall = self._check_admissible()
        if fall is not None:
            out.append(fall)
        return out

    def _events(self) -> tuple[Event, ...]:
        key = (self.phase, self.slope_rad)
        cached = self._events_cache
        if cached is not None and cached[0] == key:
            return cached[1]
        common = (
            watch(FallReason.FELL_BACKWARD.value, guards.FELL_BACKWARD),
            watch(FallReason.FLIGHT.value, guards.FLIGHT),
        )
        events: tuple[Event, ...]
        if self.phase is Phase.TO_MID_STANCE:
            events = (watch("mid_stance", guards.MID_STANCE), *common)
        else:
            events = (
                watch("strike", guards.SWING_FOOT_CONTACT),
                *common,
                watch(FallReason.NO_HEEL_STRIKE.value, guards.HIP_DOWN),
            )
        self._events_cache = (key, events)
        return events

    def _clearance(self, strike_time: float) -> tuple[float, float]:
        """(min_foot_clearance, max_foot_dip) of the swing so far."""
        if not len(self._swing_traces):
            return math.nan, 0.0
        rows = self._swing_traces.rows()
        t, theta, phi = rows[:, 0], rows[:, 1], rows[:, 3]
        return min_clearance_ahead(t, theta, phi, strike_time), max_dip_ahead(theta, phi)

    def _strike(self) -> FootStrikeEvent:
        before = self.state
        old_slope = self.slope_rad
        after = heel_strike(before, self.push_off)
        new_slope = self.terrain.slope_at_step(self.step + 1)
        if new_slope != old_slope:
            # Keep the stance leg's angle to gravity (theta - slope) continuous across the change.
            after = after._replace(theta=after.theta + new_slope - old_slope)
        clearance, dip = self._clearance(self.time)
        vertex = self.vertex_rad
        # one array (min is exact); column 0 (times) differs between the two and is not read
        rows = np.concatenate((self._approach_traces.rows(), self._swing_traces.rows()))
        least = (
            float(np.min(foot_height_over_ground(rows[:, 1], rows[:, 3], vertex)))
            if len(rows)
            else math.nan
        )
        event = FootStrikeEvent(
            step=self.step,
            time=self.time,
            before=before,
            after=after,
            push_off=self.push_off,
            slope_rad=old_slope,
            new_slope_rad=new_slope,
            min_foot_clearance=clearance,
            max_foot_dip=dip,
            min_foot_height=least,
            vertex_rad=vertex,
        )
        self.state = after
        self.phase = Phase.TO_MID_STANCE
        self.push_off = 0.0
        self._swing_traces.clear()
        self._approach_traces.clear()
        self.vertex_rad = new_slope - old_slope
        return event

    def _mid_stance_reached(self) -> list[SimEvent]:
        self.phase = Phase.TO_STRIKE
        self.last_step_hip_work = self.hip_work_step
        self.last_step_hip_work_positive = self.hip_work_positive_step
        self.last_step_hip_work_negative = self.hip_work_negative_step
        self.hip_work_step = self.hip_work_positive_step = self.hip_work_negative_step = 0.0
        impulse = self.pending_step_impulses.pop(self.step, 0.0)
        out: list[SimEvent] = []
        if impulse != 0.0:
            fall = self.apply_impulse_now(impulse)
            if fall is not None:
                return [fall]
        out.append(MidStanceEvent(self.step, self.time, self.state, self.slope_rad, impulse))
        return out

    def _check_admissible(self) -> FallEvent | None:
        backward, flight = admissibility_margin(
            self.state.theta, self.state.theta_dot, self.slope_rad
        )
        if backward <= 0.0:
            return self._fall(FallReason.FELL_BACKWARD)
        if flight <= 0.0:
            return self._fall(FallReason.FLIGHT)
        return None

    def _fall(self, reason: FallReason) -> FallEvent:
        self.fallen = FallEvent(self.step, self.time, self.state, reason)
        return self.fallen


__all__ = [
    "ContactEvent",
    "FallEvent",
    "FallReason",
    "FootStrikeEvent",
    "MidStanceEvent",
    "Phase",
    "SimEvent",
    "WalkerSimulator",
]
