"""Between core values and messages: the time scale, stamps, joint states.

The core is dimensionless (time in units of sqrt(l/g)); ``/clock`` and header stamps are physical
seconds. Tick N has the exact stamp N / rate, so the tick index survives the round trip through a
``sensor_msgs/JointState`` stamp. The standard messages are SI (REP 103): a joint state's rates are
rad/s and its efforts N m (``core.sim.sensors.SiJoints``); so is ``walker_msgs/HipTorque``'s
effort. The other ``walker_msgs`` carry the core's dimensionless values, each field's unit in its
comment, and a time beside a header stamp is named ``time_dimensionless``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from builtin_interfaces.msg import Time
from sensor_msgs.msg import JointState
from walker_msgs.msg import Contact, DisturbanceOutcome, Fall, FootStrike, MidStance, Terrain

from walker_ros import cdr
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.core.sim.closed_loop import control_tick
from walker_ros.core.sim.hybrid_sim import FallEvent, MidStanceEvent
from walker_ros.core.sim.lockstep import DisturbanceOutcome as CoreOutcome
from walker_ros.core.sim.lockstep import MidStanceOut
from walker_ros.core.sim.runner import ContactReport, StrikeReport
from walker_ros.core.sim.sensors import SiJoints

JOINT_NAMES = list(cdr.JOINT_NAMES)  # theta (from the slope normal) and phi (inter-leg angle)


@dataclass(frozen=True)
class TimeScale:
    control_rate_hz: float
    leg_length_m: float
    gravity_m_s2: float

    @classmethod
    def from_params(cls, p: dict) -> TimeScale:
        return cls(p["control_rate_hz"], p["leg_length_m"], p["gravity_m_s2"])

    def joints(self, foot_mass_kg: float) -> SiJoints:
        """The SI conversion of joint states for this robot (the same factors everywhere)."""
        return SiJoints.of_robot(self.leg_length_m, self.gravity_m_s2, foot_mass_kg)

    @property
    def seconds_per_unit(self) -> float:
        """One dimensionless time unit in seconds: sqrt(l / g)."""
        return math.sqrt(self.leg_length_m / self.gravity_m_s2)

    @property
    def tick_dt(self) -> float:
        """Control period in dimensionless time (the core's formula, shared with walker_sim)."""
        return control_tick(self.control_rate_hz, self.leg_length_m, self.gravity_m_s2)

    @property
    def tick_seconds(self) -> float:
        return 1.0 / self.control_rate_hz

    def tick_ns(self, tick: int) -> int:
        return round(tick * 1e9 / self.control_rate_hz)

    def tick_of_ns(self, ns: int) -> int:
        return round(ns * self.control_rate_hz / 1e9)

    def stamp(self, t_dimensionless: float) -> Time:
        return ns_to_time(round(t_dimensionless * self.seconds_per_unit * 1e9))


def ns_to_time(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def time_to_ns(t: Time) -> int:
    return t.sec * 1_000_000_000 + t.nanosec


def joint_state_msg(stamp: Time, s: WalkerState, hip_effort: float, si: SiJoints) -> JointState:
    """The joint state of ``s`` (dimensionless) with the hip torque ``hip_effort`` (m g l) in SI."""
    msg = JointState()
    msg.header.stamp = stamp
    msg.header.frame_id = cdr.JOINT_FRAME
    msg.name = list(JOINT_NAMES)
    msg.position = [s.theta, s.phi]
    msg.velocity = list(si.rates_to_si(s.theta_dot, s.phi_dot))
    msg.effort = [0.0, si.torque_to_si(hip_effort)]
    return msg


JOINT_STATE_CDR = cdr.JOINT_STATE


def joint_state_bytes(stamp_ns: int, s: WalkerState, hip_effort: float, si: SiJoints) -> bytes:
    """``serialize_message(joint_state_msg(...))``, without building the message."""
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    thd, phd = si.rates_to_si(s.theta_dot, s.phi_dot)
    return JOINT_STATE_CDR.pack(
        sec, nsec, s.theta, s.phi, thd, phd, 0.0, si.torque_to_si(hip_effort)
    )


def walker_state_from_joint_state_cdr(values: tuple, si: SiJoints) -> tuple[int, WalkerState]:
    """(stamp ns, dimensionless state) from ``JOINT_STATE_CDR.unpack`` values (SI);
    ``ValueError`` if not finite."""
    sec, nsec, th, ph, thd, phd = values[:6]
    if not all(math.isfinite(v) for v in (th, ph, thd, phd)):
        raise ValueError(f"non-finite joint values {[th, ph, thd, phd]}")
    thd, phd = si.rates_from_si(thd, phd)
    return sec * 1_000_000_000 + nsec, WalkerState(th, thd, ph, phd)


def walker_state_from_joint_state(msg: JointState, si: SiJoints) -> WalkerState:
    """The measured (dimensionless) state in an SI joint-state message; ``ValueError`` says what
    is wrong with it."""
    if list(msg.name) != JOINT_NAMES:
        raise ValueError(f"joint names {list(msg.name)}, expected {JOINT_NAMES}")
    if len(msg.position) != 2 or len(msg.velocity) != 2:
        raise ValueError(
            f"{len(msg.position)} positions and {len(msg.velocity)} velocities, expected 2 and 2"
        )
    vals = [*msg.position, *msg.velocity]
    if not all(math.isfinite(v) for v in vals):
        raise ValueError(f"non-finite joint values {vals}")
    thd, phd = si.rates_from_si(msg.velocity[0], msg.velocity[1])
    return WalkerState(msg.position[0], thd, msg.position[1], phd)


def step_command_problem(msg, p: dict) -> str | None:
    """Why a ``walker_msgs/StepCommand`` cannot be used with the step limits ``p`` (the shared
    parameters phi_strike_min_rad, phi_strike_max_rad, push_off_max), or None if it can."""
    lo, hi = p["phi_strike_min_rad"], p["phi_strike_max_rad"]
    if not (math.isfinite(msg.phi_strike) and lo <= msg.phi_strike <= hi):
        return f"phi_strike {msg.phi_strike} outside [{lo}, {hi}] rad"
    if not (math.isfinite(msg.push_off) and 0.0 <= msg.push_off <= p["push_off_max"]):
        return f"push_off {msg.push_off} outside [0, {p['push_off_max']}]"
    if not (math.isfinite(msg.theta_dot_mid) and msg.theta_dot_mid < 0.0):
        return f"theta_dot_mid {msg.theta_dot_mid} is not a forward velocity"
    if not math.isfinite(msg.slope_est):
        return f"slope_est {msg.slope_est}"
    return None


# -- the simulator's events as walker_msgs ----------------------------------------------------
def event_msg(ts: TimeScale, cls, time_dimensionless: float, **fields):
    """A ``walker_msgs`` event of type ``cls`` at sim time ``time_dimensionless``, the one place
    its time is written: the header stamp (the same time in s, to the ns) and, in every event
    but Terrain, the field ``time_dimensionless`` (full precision)."""
    if "time_dimensionless" in cls.get_fields_and_field_types():
        fields["time_dimensionless"] = time_dimensionless
    msg = cls(**fields)
    msg.header.stamp = ts.stamp(time_dimensionless)
    return msg


def mid_stance_msg(ts: TimeScale, out: MidStanceOut) -> MidStance:
    ev, m = out.report.event, out.report.measured
    return event_msg(
        ts,
        MidStance,
        ev.time,
        step=ev.step,
        tick=out.next_tick,
        theta_dot=m.theta_dot,
        phi=m.phi,
        phi_dot=m.phi_dot,
        impulse_applied=ev.impulse_applied,
        theta_dot_true=ev.state.theta_dot,
        hip_work_last_step=out.hip_work_last_step,
        late_ticks=out.late_ticks_last_step,
    )


def terrain_msg(ts: TimeScale, ev: MidStanceEvent) -> Terrain:
    return event_msg(ts, Terrain, ev.time, step=ev.step, slope=ev.slope_rad)


def foot_strike_msg(ts: TimeScale, rep: StrikeReport) -> FootStrike:
    ev = rep.event
    return event_msg(
        ts,
        FootStrike,
        ev.time,
        step=ev.step,
        phi_before=rep.phi_measured,
        stance_angle_to_gravity=rep.stance_angle_to_gravity_measured,
        theta_dot_before=ev.before.theta_dot,
        theta_dot_after=ev.after.theta_dot,
        push_off=ev.push_off,
        min_foot_clearance=ev.min_foot_clearance,
        max_foot_dip=ev.max_foot_dip,
        phi_before_true=ev.before.phi,
        min_foot_height=ev.min_foot_height,
        vertex_rad=ev.vertex_rad,
    )


def contact_msg(ts: TimeScale, rep: ContactReport) -> Contact:
    ev = rep.event
    return event_msg(
        ts,
        Contact,
        ev.time,
        step=ev.step,
        phi_before=rep.phi_measured,
        stance_angle_to_gravity=rep.stance_angle_to_gravity_measured,
        theta_dot_before=rep.theta_dot_measured,
        push_off_planned=ev.push_off,
        phi_before_true=ev.before.phi,
    )


def fall_msg(ts: TimeScale, ev: FallEvent) -> Fall:
    return event_msg(
        ts,
        Fall,
        ev.time,
        step=ev.step,
        reason=ev.reason.value,
        theta=ev.state.theta,
        theta_dot=ev.state.theta_dot,
    )


def disturbance_outcome_msg(ts: TimeScale, out: CoreOutcome) -> DisturbanceOutcome:
    return event_msg(
        ts,
        DisturbanceOutcome,
        out.time,
        request_id=out.request_id,
        status=out.status,
        reason=out.reason,
        impulse=out.impulse,
        at_step=out.at_step,
        step=max(out.step, 0),
    )
