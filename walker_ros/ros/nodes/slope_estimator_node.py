"""slope_estimator_node: the slope from what the robot measures at each heel strike.

At a strike the slope normal bisects the legs, so the hip encoder (phi-) and the stance leg's angle
to gravity give one measurement per step; a Kalman filter with an innovation gate fuses them and
detects slope changes (walker_ros.core.control.slope_estimator). Publishes the prior at start (step
-1, latched) and one estimate per strike. With the push-off chosen at contact (the robust walker)
the same measurement comes first in the contact report, before the impact; the estimate is made
from whichever of the two arrives first for a step (the same numbers), once.
"""

from __future__ import annotations

import math
import sys

from walker_msgs.msg import Contact, FootStrike, SlopeEstimate

from walker_ros.core.control.slope_estimator import (
    SlopeEstimate as CoreEstimate,
)
from walker_ros.core.control.slope_estimator import (
    SlopeEstimator,
    SlopeEstimatorParams,
    measurement_variance_for,
)
from walker_ros.core.control.step_join import StepWindow
from walker_ros.ros import node_params, qos
from walker_ros.ros.node_base import WalkerNode
from walker_ros.ros.process import run_node


class SlopeEstimatorNode(WalkerNode):
    """Slope estimator node (see the module docstring)."""

    PARAMS = node_params.SLOPE_ESTIMATOR

    def __init__(self, cli_args: list[str] | None = None) -> None:
        super().__init__("slope_estimator", cli_args=cli_args)
        p = self.p
        r = p["measurement_variance"] or measurement_variance_for(p["sensor_noise_std_rad"])
        self.estimator = SlopeEstimator(
            SlopeEstimatorParams(
                initial_slope_rad=p["initial_slope_rad"],
                initial_variance=p["initial_variance"],
                process_variance=p["process_variance"],
                measurement_variance=r,
                gate_sigma=p["gate_sigma"],
            )
        )
        self.last_step = -1
        self.window = StepWindow()  # the strikes' plausible steps: the last one +- a few
        self.pub = self.publisher(SlopeEstimate, qos.SLOPE_ESTIMATE, qos.EVENTS)
        self.subscribe(FootStrike, qos.FOOT_STRIKE, self.on_strike, qos.EVENTS)
        self.subscribe(Contact, qos.CONTACT, lambda m: self.on_strike(m, qos.CONTACT), qos.EVENTS)
        self.publish(self.estimator.estimate, None)

    def publish(self, est: CoreEstimate, stamp) -> None:
        msg = SlopeEstimate(
            step=est.step,
            slope=est.slope_rad,
            variance=est.variance,
            measurement=est.measurement_rad,
            change_detected=est.change_detected,
        )
        if stamp is not None:
            msg.header.stamp = stamp
        self.pub.publish(msg)

    def on_strike(self, msg: FootStrike | Contact, topic: str = qos.FOOT_STRIKE) -> None:
        why = self.window.problem(msg.step)
        if why is not None:  # e.g. a step 2^31 that would make every real strike look old
            self.reject(topic, why)
            return
        if msg.step <= self.last_step and self.last_step >= 0:
            return  # a re-delivered old event, or the strike of a contact already measured
        vals = (msg.phi_before, msg.stance_angle_to_gravity)
        if not all(math.isfinite(v) for v in vals) or not -math.pi < msg.phi_before < 0.0:
            self.reject(topic, f"unusable strike angles {vals}")
            return
        est = self.estimator.update(msg.step, msg.phi_before, msg.stance_angle_to_gravity)
        self.last_step = msg.step
        self.window.advance(msg.step)
        if est.change_detected:
            self.get_logger().info(
                f"slope change detected at strike {msg.step}: {est.slope_rad:.5f} rad"
            )
        self.publish(est, msg.header.stamp)

    def diagnostic_values(self) -> dict[str, str]:
        e = self.estimator.estimate
        return {"slope (rad)": f"{e.slope_rad:.6f}", "variance": f"{e.variance:.3g}"}


def main(argv: list[str] | None = None) -> int:
    return run_node(SlopeEstimatorNode, "slope_estimator_node", argv)


if __name__ == "__main__":
    sys.exit(main())
