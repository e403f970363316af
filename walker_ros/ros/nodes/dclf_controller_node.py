"""dclf_controller_node: the DCLF step law (paper eq. 11-18) at every mid-stance.

For mid-stance k it takes the measured velocity theta'_k, the supervisor's reference for step k
and the slope estimate after strike k - 1, and publishes the step command: the step angle phi_k-
(or the push-off on flat and uphill ground), the target and predicted theta'_{k+1}, V_k and the
predicted V_{k+1} = (1 - lambda) V_k, and whether the limits made it saturate
(walker_ros.core.control.dclf). ``lambda`` may be changed while the node runs.

With the push-off chosen at contact (the robust walker; the simulator's ``push_off_timing``) it
also answers each contact of step k, once the slope estimate after that contact is there, with
step k's push-off (walker_msgs/PushOff, ``dclf.contact_push_off``: eq. 18 with the measured
theta'- on the ground just measured, and the floor that clears the vertical).
"""

from __future__ import annotations

import math
import sys
from dataclasses import replace

from rcl_interfaces.msg import SetParametersResult
from walker_msgs.msg import Contact, GaitReference, MidStance, PushOff, SlopeEstimate, StepCommand

from walker_ros.core.control.dclf import DclfParams, contact_push_off, dclf_step_command
from walker_ros.core.control.step_join import StepJoin
from walker_ros.ros import node_params, qos
from walker_ros.ros.event_checks import (
    contact_problem,
    forward_mid_stance_problem,
    slope_estimate_problem,
)
from walker_ros.ros.node_base import WalkerNode
from walker_ros.ros.params import check_step_limits
from walker_ros.ros.process import run_node

REGIMES = ("step_length", "push_off")  # what dclf_step_command takes from a reference


class DclfControllerNode(WalkerNode):
    """DCLF controller node (see the module docstring)."""

    PARAMS = node_params.DCLF_CONTROLLER
    #: the law's root solver (scipy.optimize) and the nominal gait it may look up
    COMPILED = ("walker_ros.core.control.dclf", "walker_ros.core.gait.nominal_gait")

    def __init__(self, cli_args: list[str] | None = None) -> None:
        super().__init__("dclf_controller", cli_args=cli_args)
        p = self.p
        check_step_limits(p)
        self.params = DclfParams(
            lambda_=p["lambda"],
            phi_min_rad=p["phi_strike_min_rad"],
            phi_max_rad=p["phi_strike_max_rad"],
            push_off_max=p["push_off_max"],
            flat_slope_threshold_rad=p["flat_slope_threshold_rad"],
            contact_slope_tolerance_rad=p["contact_slope_tolerance_rad"],
            vertical_speed_min=p["vertical_speed_min"],
        )
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.join = StepJoin("mid", {"reference": 0, "estimate": -1})
        self.contacts = StepJoin("contact", {"estimate": 0})
        self.commands: dict = {}  # step -> the core StepCommand sent for it (the last few)
        self.pub = self.publisher(StepCommand, qos.STEP_COMMAND, qos.EVENTS)
        self.pub_push_off = self.publisher(PushOff, qos.PUSH_OFF, qos.EVENTS)
        self.subscribe(MidStance, qos.MID_STANCE, self.on_mid, qos.EVENTS)
        self.subscribe(GaitReference, qos.GAIT_REFERENCE, self.on_reference, qos.EVENTS)
        self.subscribe(SlopeEstimate, qos.SLOPE_ESTIMATE, self.on_estimate, qos.EVENTS)
        self.subscribe(Contact, qos.CONTACT, self.on_contact, qos.EVENTS)

    def on_set_parameters(self, params) -> SetParametersResult:
        for prm in params:
            if prm.name == "lambda":  # the range was checked by rclpy from the descriptor
                self.params = replace(self.params, lambda_=float(prm.value))
                self.get_logger().info(f"lambda set to {prm.value}")
        return SetParametersResult(successful=True)

    def on_mid(self, msg: MidStance) -> None:
        ready = self.take_step(self.join, "mid", msg, qos.MID_STANCE, forward_mid_stance_problem)
        self.process(ready)

    def reference_problem(self, msg: GaitReference) -> str | None:
        if not (math.isfinite(msg.theta_dot_ref) and math.isfinite(msg.phi_ref)):
            return f"reference {msg.theta_dot_ref}, {msg.phi_ref}"
        if self.p["regime_from_reference"] and msg.regime not in REGIMES:
            return f"regime {msg.regime[:40]!r} is not one of {REGIMES}"
        return None

    def on_reference(self, msg: GaitReference) -> None:
        ready = self.take_step(
            self.join, "reference", msg, qos.GAIT_REFERENCE, self.reference_problem
        )
        self.process(ready)

    def on_estimate(self, msg: SlopeEstimate) -> None:
        mids, contacts = self.take_step(
            [self.join, self.contacts], "estimate", msg, qos.SLOPE_ESTIMATE, slope_estimate_problem
        )
        self.process(mids)
        self.answer_contacts(contacts)

    def on_contact(self, msg: Contact) -> None:
        ready = self.take_step(self.contacts, "contact", msg, qos.CONTACT, contact_problem)
        self.answer_contacts(ready)

    def answer_contacts(self, ready) -> None:
        for k, inputs in ready:
            cmd = self.commands.get(k)
            if cmd is None:  # not our command (restarted since): the sim's fallback applies
                self.counters["contacts without a command"] += 1
                continue
            c: Contact = inputs["contact"]
            ans = contact_push_off(
                cmd,
                c.theta_dot_before,
                c.phi_before,
                c.stance_angle_to_gravity,
                inputs["estimate"].slope,
                self.params,
            )
            out = PushOff(
                step=k,
                push_off=ans.push_off,
                planned_push_off=ans.planned_push_off,
                push_off_replan=ans.push_off_replan,
                push_off_floor=ans.push_off_floor,
                theta_dot_target=ans.theta_dot_target,
                slope_est=ans.slope_est_rad,
                saturated=ans.saturated,
                reason=ans.reason,
            )
            out.header.stamp = c.header.stamp
            self.pub_push_off.publish(out)
            if ans.push_off != ans.planned_push_off:
                self.counters["push-offs changed at contact"] += 1

    def process(self, ready) -> None:
        for k, inputs in ready:
            mid: MidStance = inputs["mid"]
            ref: GaitReference = inputs["reference"]
            cmd = dclf_step_command(
                k,
                mid.theta_dot,
                ref.theta_dot_ref,
                inputs["estimate"].slope,
                ref.phi_ref,
                self.params,
                ref.regime if self.p["regime_from_reference"] else None,
            )
            self.commands[k] = cmd
            for old in [s for s in self.commands if s < k - 8]:
                del self.commands[old]
            out = StepCommand(
                step=k,
                phi_strike=cmd.phi_strike,
                push_off=cmd.push_off,
                theta_dot_mid=cmd.theta_dot_mid,
                theta_dot_ref=cmd.theta_dot_ref,
                theta_dot_target=cmd.theta_dot_target,
                dclf_lambda=self.params.lambda_,  # the rate the command was computed with
                theta_dot_predicted=cmd.theta_dot_predicted,
                v_k=cmd.v_k,
                v_next_predicted=cmd.v_next_predicted,
                slope_est=cmd.slope_est_rad,
                saturated=cmd.saturated,
                regime=cmd.regime,
                reason=cmd.reason,
            )
            out.header.stamp = mid.header.stamp
            self.pub.publish(out)
            if cmd.saturated:
                self.counters["saturated steps"] += 1
                self.get_logger().warning(f"step {k}: {cmd.reason}", throttle_duration_sec=5.0)

    def diagnostic_values(self) -> dict[str, str]:
        return {"lambda": f"{self.params.lambda_:g}"}


def main(argv: list[str] | None = None) -> int:
    return run_node(DclfControllerNode, "dclf_controller_node", argv)


if __name__ == "__main__":
    sys.exit(main())
