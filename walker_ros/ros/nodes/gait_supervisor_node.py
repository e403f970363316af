"""gait_supervisor_node: disturbance rejection versus gait transition (paper sec. 3.5).

For each mid-stance k it takes the slope estimate after strike k - 1 and the measured strike
angle of step k - 1 and publishes the reference gait for step k: mode (tracking,
rejecting_disturbance, gait_transition), reference mid-stance velocity, step angle, regime and the
reason (walker_ros.core.control.gait_supervisor).
"""

from __future__ import annotations

import math
import sys

from walker_msgs.msg import FootStrike, GaitReference, MidStance, SlopeEstimate

from walker_ros.core.control.gait_supervisor import (
    GaitSupervisor,
    SupervisorParams,
)
from walker_ros.core.control.step_join import StepJoin
from walker_ros.ros import node_params, qos
from walker_ros.ros.event_checks import mid_stance_problem, slope_estimate_problem
from walker_ros.ros.node_base import WalkerNode
from walker_ros.ros.process import run_node


class GaitSupervisorNode(WalkerNode):
    """Gait supervisor node (see the module docstring)."""

    #: the kernel, the continued long-gait branch the exact reference looks up, and the nominal
    #: gait's solver (flat and uphill references)
    COMPILED = (
        "walker_ros.core.dynamics.kernel",
        "walker_ros.core.gait.poincare",
        "walker_ros.core.gait.nominal_gait",
    )

    PARAMS = node_params.GAIT_SUPERVISOR

    def __init__(self, cli_args: list[str] | None = None) -> None:
        super().__init__("gait_supervisor", cli_args=cli_args)
        p = self.p
        fixed = p["theta_dot_ref_fixed"] if p["theta_dot_ref_fixed"] != 0.0 else math.nan
        self.supervisor = GaitSupervisor(
            SupervisorParams(
                reference_mode=p["reference_mode"],
                theta_dot_ref_fixed=fixed,
                slope_change_threshold_rad=p["slope_change_threshold_rad"],
                disturbance_threshold=p["disturbance_threshold"],
                flat_slope_threshold_rad=p["flat_slope_threshold_rad"],
                regime_hysteresis_rad=p["regime_hysteresis_rad"],
            )
        )
        self.join = StepJoin("mid", {"estimate": -1, "strike": -1}, ("strike",))
        self.pub = self.publisher(GaitReference, qos.GAIT_REFERENCE, qos.EVENTS)
        self.subscribe(MidStance, qos.MID_STANCE, self.on_mid, qos.EVENTS)
        self.subscribe(SlopeEstimate, qos.SLOPE_ESTIMATE, self.on_estimate, qos.EVENTS)
        self.subscribe(FootStrike, qos.FOOT_STRIKE, self.on_strike, qos.EVENTS)

    def on_mid(self, msg: MidStance) -> None:
        self.process(self.take_step(self.join, "mid", msg, qos.MID_STANCE, mid_stance_problem))

    def on_estimate(self, msg: SlopeEstimate) -> None:
        self.process(
            self.take_step(self.join, "estimate", msg, qos.SLOPE_ESTIMATE, slope_estimate_problem)
        )

    def on_strike(self, msg: FootStrike) -> None:
        self.process(self.take_step(self.join, "strike", msg, qos.FOOT_STRIKE))

    def process(self, ready) -> None:
        for k, inputs in ready:
            mid: MidStance = inputs["mid"]
            strike: FootStrike | None = inputs["strike"]
            last_phi = strike.phi_before if strike is not None else None
            ref = self.supervisor.update(k, mid.theta_dot, inputs["estimate"].slope, last_phi)
            out = GaitReference(
                step=k,
                mode=ref.mode.value,
                theta_dot_ref=ref.theta_dot_ref,
                phi_ref=ref.phi_ref,
                slope_ref=ref.slope_ref_rad,
                regime=ref.regime,
                reason=ref.reason,
            )
            out.header.stamp = mid.header.stamp
            self.pub.publish(out)
            self.counters[f"steps {ref.mode.value}"] += 1


def main(argv: list[str] | None = None) -> int:
    return run_node(GaitSupervisorNode, "gait_supervisor_node", argv)


if __name__ == "__main__":
    sys.exit(main())
