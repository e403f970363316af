"""swing_controller_node: the swing trajectory and the hip torque of every control tick.

For each step command it plans the swing from the measured mid-stance state to the commanded strike
angle (walker_ros.core.control.swing_planner) and answers the joint state of every control tick with
the hip torque that tracks the plan (walker_ros.core.control.swing_control). Each answer says which
plan it came from and whether that step's strike had been seen; if a later message changes that (the
step command or the strike arrives after the joint state), the tick is answered again, so in
lockstep the simulator always applies the torque computed with what the controller must know.
"""

from __future__ import annotations

import math
import sys

from sensor_msgs.msg import JointState
from walker_msgs.msg import FootStrike, HipTorque, MidStance, StepCommand

from walker_ros import cdr
from walker_ros.core.control.step_join import StepJoin
from walker_ros.core.control.swing_control import SwingController, SwingControlParams
from walker_ros.core.dynamics.state import WalkerState
from walker_ros.ros import node_params, qos
from walker_ros.ros.convert import (
    JOINT_STATE_CDR,
    TimeScale,
    step_command_problem,
    time_to_ns,
    walker_state_from_joint_state,
    walker_state_from_joint_state_cdr,
)
from walker_ros.ros.node_base import WalkerNode
from walker_ros.ros.params import check_step_limits
from walker_ros.ros.process import run_node


class SwingControllerNode(WalkerNode):
    """Swing controller node (see the module docstring)."""

    COMPILED = ("walker_ros.core.dynamics.kernel", "walker_ros.core.control.swing_control")

    PARAMS = node_params.SWING_CONTROLLER

    def __init__(self, cli_args: list[str] | None = None) -> None:
        super().__init__("swing_controller", cli_args=cli_args)
        p = self.p
        check_step_limits(p)
        self.ts = TimeScale.from_params(p)
        self.dt = self.ts.tick_dt
        # joint states arrive in SI and are read back here; the torque leaves in N m
        self.si = self.ts.joints(p["foot_mass_kg"])
        self.swing = SwingController(
            SwingControlParams(
                torque_limit=p["torque_limit"],
                correction_horizon=p["correction_horizon"],
                aim_strike=p["aim_strike"],
                planner=p["swing_planner"],
            )
        )
        self.plan_step = -1
        self.struck: set[int] = set()
        self.latest: tuple[int, WalkerState, int] | None = None  # tick, state, stamp (ns)
        self.answered: tuple[int, int, bool] | None = None  # tick, step, swing_active
        self.join = StepJoin("command", {"mid": 0}, clock="mid")  # the sim sets the window
        self.pub = self.publisher(HipTorque, qos.HIP_TORQUE, qos.CONTROL)
        self.subscribe(StepCommand, qos.STEP_COMMAND, self.on_command, qos.EVENTS)
        self.subscribe(MidStance, qos.MID_STANCE, self.on_mid, qos.EVENTS)
        self.subscribe(FootStrike, qos.FOOT_STRIKE, self.on_strike, qos.EVENTS)
        self.subscribe(
            JointState,
            qos.JOINT_STATES,
            self.on_joint_state,
            qos.CONTROL,
            fast=(JOINT_STATE_CDR.unpack, self.on_joint_state_cdr),
        )

    def on_command(self, msg: StepCommand) -> None:
        problem = step_command_problem(msg, self.p)
        if problem is not None:
            self.reject(qos.STEP_COMMAND, problem)
            return
        self.plan_ready(self.put_step(self.join, "command", msg.step, msg, qos.STEP_COMMAND))

    def on_mid(self, msg: MidStance) -> None:
        if not all(
            math.isfinite(v) for v in (msg.time_dimensionless, msg.phi, msg.phi_dot, msg.theta_dot)
        ):
            self.reject(qos.MID_STANCE, "non-finite fields")
            return
        self.plan_ready(self.put_step(self.join, "mid", msg.step, msg, qos.MID_STANCE))

    def plan_ready(self, ready) -> None:
        for k, inputs in ready:
            cmd: StepCommand = inputs["command"]
            mid: MidStance = inputs["mid"]
            self.swing.plan_step(
                k,
                cmd.phi_strike,
                cmd.theta_dot_mid,
                cmd.slope_est,
                mid.time_dimensionless,
                mid.phi,
                mid.phi_dot,
            )
            self.plan_step = k
            self.reanswer()

    def on_strike(self, msg: FootStrike) -> None:
        self.struck.add(msg.step)
        if len(self.struck) > 64:
            self.struck.discard(min(self.struck))
        if msg.step == self.plan_step:
            self.swing.on_strike(msg.time_dimensionless)
            self.reanswer()

    def on_joint_state(self, msg: JointState) -> None:
        try:
            state = walker_state_from_joint_state(msg, self.si)
        except ValueError as exc:
            self.reject(qos.JOINT_STATES, str(exc))
            return
        self.joint_state(time_to_ns(msg.header.stamp), state)

    def on_joint_state_cdr(self, values: tuple) -> None:
        """The sim's joint states, read straight from their bytes (walker_ros.cdr)."""
        try:
            ns, state = walker_state_from_joint_state_cdr(values, self.si)
        except ValueError as exc:
            self.reject(qos.JOINT_STATES, str(exc))
            return
        self.joint_state(ns, state)

    def joint_state(self, stamp_ns: int, state: WalkerState) -> None:
        self.latest = (self.ts.tick_of_ns(stamp_ns), state, stamp_ns)
        self.answer()

    def tags(self) -> tuple[int, bool]:
        return self.plan_step, self.plan_step >= 0 and self.plan_step not in self.struck

    def reanswer(self) -> None:
        if self.latest is None or self.answered is None:
            return
        tick = self.latest[0]
        if tick * self.dt < self.swing.t_mid:
            return  # a tick from before this plan's mid-stance: nothing to redo
        if self.answered == (tick, *self.tags()):
            return
        self.counters["ticks answered again"] += 1
        self.answer()

    def answer(self) -> None:
        assert self.latest is not None
        tick, state, stamp_ns = self.latest
        step, active = self.tags()
        t = tick * self.dt
        effort = (
            self.swing.torque(t, self.dt, state)
            if active
            else self.swing.approach_torque(t, self.dt, state)  # clearance: strike to mid-stance
        )
        sec, nsec = divmod(stamp_ns, 1_000_000_000)
        effort_n_m = self.si.torque_to_si(effort)
        self.pub.publish(cdr.HIP_TORQUE.pack(sec, nsec, tick, step, active, effort_n_m))
        self.answered = (tick, step, active)


def main(argv: list[str] | None = None) -> int:
    return run_node(SwingControllerNode, "swing_controller_node", argv)


if __name__ == "__main__":
    sys.exit(main())
