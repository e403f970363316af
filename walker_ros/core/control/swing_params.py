"""The swing controller's parameters (``swing_control``), in a module without compiled code: the
nodes' parameter tables (``walker_ros.ros.node_params``) are read by every node, also those that
run no swing controller, and importing numba costs such a process ~0.4 s and ~60 MB."""

from __future__ import annotations

from dataclasses import dataclass

from walker_ros.core.control.swing_constraint import DEFAULT_PASS_RATE, DEFAULT_PLANNER, PLANNERS
from walker_ros.core.declared import check_fields, declared
from walker_ros.core.dynamics.substep import DEFAULT_MAX_SUBSTEP

#: Default correction horizon in dimensionless time (0.2 sqrt(l/g): 64 ms for l = 1 m).
DEFAULT_CORRECTION_HORIZON = 0.2


@dataclass(frozen=True)
class SwingControlParams:
    torque_limit: float = declared(
        50.0, "largest |hip torque| commanded", unit="m g l", range=(1e-3, 1e6)
    )
    correction_horizon: float = declared(
        DEFAULT_CORRECTION_HORIZON,
        "time over which a tracking error is removed (see the module's docs)",
        unit="sqrt(l/g)",
        range=(1e-3, 10.0),
    )
    aim_strike: bool = declared(
        True, "in the last two ticks, aim the strike at the commanded angle with the model"
    )
    max_substep: float = DEFAULT_MAX_SUBSTEP
    planner: str = declared(
        DEFAULT_PLANNER,
        "clearance: the swing constraint that keeps the foot above the ground; cubic: the paper's",
        choices=PLANNERS,
    )
    pass_rate: float = DEFAULT_PASS_RATE  # clearance: phi' - 2 theta' at mid-stance is -this

    def __post_init__(self) -> None:
        check_fields(self)
        if not self.pass_rate > 0:
            raise ValueError("pass_rate must be > 0")
