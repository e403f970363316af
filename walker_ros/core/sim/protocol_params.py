"""The lockstep protocol's parameters (``lockstep.SimProtocol``), in a module without compiled
code: the nodes' parameter tables (``walker_ros.ros.node_params``) are read by every node, also
those that run no simulator, and importing numba costs such a process ~0.4 s and ~60 MB."""

from __future__ import annotations

from dataclasses import dataclass

from walker_ros.core.control.dclf import DclfParams
from walker_ros.core.control.swing_constraint import DEFAULT_PASS_RATE, DEFAULT_PLANNER
from walker_ros.core.declared import check_fields, declared, declared_as
from walker_ros.core.sim.scenario import MAX_STEPS


@dataclass(frozen=True)
class ProtocolParams:
    steps: int  # mid-stances to walk after step 0
    controlled: bool  # wait for step commands and torques (False: the passive walker)
    realtime: bool = False
    command_timeout_s: float = declared(
        2.0,
        "lockstep: wall seconds to wait for a torque or step command; then the rest of "
        "that step goes on its swing plan's feed-forward (no torque) or passive (no step "
        "command: zero hip torque, no push-off) (0: wait forever)",
        unit="s",
        range=(0.0, 3600.0),
    )
    first_answer_timeout_s: float = 0.0  # ... before a controller's first answer (0: the same)
    reask_s: float = 0.5  # lockstep: re-send the awaited joint state after this long
    recorder_lag_ticks: int = 0  # lockstep: pause while the recorder is this far behind (0: no)
    recorder_timeout_s: float = 5.0  # ... and walk on after this long without its progress
    max_hip_torque: float = declared(
        100.0, "largest |hip torque| accepted", unit="m g l", range=(0.0, 1e6)
    )
    max_impulse: float = declared(
        0.5,
        "largest total |impulse| of the disturbances accepted for one step (they add up)",
        unit="M sqrt(g l)",
        range=(0.0, 10.0),
    )
    max_steps_ahead: int = declared(
        100,
        "a disturbance 'at step k' is accepted only for k at most this many steps after the last "
        "mid-stance (and not after the run's last step)",
        range=(1, MAX_STEPS),
    )
    on_fall: str = declared(
        "stop",
        "stop: end the run (status 3); reset: restart at the gait of the current slope",
        choices=("stop", "reset"),
    )
    # the gait a reset starts in (initial_state):
    flat_slope_threshold_rad: float = declared_as(DclfParams, "flat_slope_threshold_rad")
    push_off_at_contact: bool = False  # pause at each contact for its push-off (robust default)
    push_off_max: float = declared_as(DclfParams, "push_off_max")  # largest answer accepted
    swing_planner: str = DEFAULT_PLANNER  # the swing controller's (late ticks, the reset start)
    pass_rate: float = DEFAULT_PASS_RATE  # ... and its clearance constraint's (the reset start)

    def __post_init__(self) -> None:
        check_fields(self)
