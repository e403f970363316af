"""The parameters of every walker node: name, default, description and allowed range or values
(``params.ParamSpec``). Each node declares its table at start (``WalkerNode``); ``<exe> --help``
prints it, and ``config/<node>.yaml`` holds the shipped values. The time scale, the sensor noise
and the step limits are shared by several nodes (``params.py``)."""

from __future__ import annotations

from walker_ros.core.control.gait_supervisor import REFERENCE_MODES
from walker_ros.core.sim.scenario import MAX_STEPS
from walker_ros.ros import qos
from walker_ros.ros.params import (
    FOOT_MASS,
    SCENARIO,
    SENSOR_NOISE,
    STEP_LIMITS,
    TIME_SCALE,
    ParamSpec,
)

#: sim_node
SIM = (
    SCENARIO,
    ParamSpec(
        "steps",
        0,
        "mid-stances to walk after step 0 (0: the scenario's; at most the scenario limit)",
        (0, MAX_STEPS),
    ),
    ParamSpec(
        "control",
        "scenario",
        "dclf: wait for step commands and torques; passive: none; scenario: its 'control'",
        choices=("scenario", "dclf", "passive"),
    ),
    ParamSpec("mode", "lockstep", "time synchronisation", choices=("lockstep", "realtime")),
    ParamSpec(
        "push_off_timing",
        "scenario",
        "contact: pause at each contact for its push-off (walker_msgs/PushOff; lockstep; the "
        "robust walker); mid_stance: the step command's; scenario: its 'push_off' (the "
        "default walker: contact; the paper's references: mid_stance)",
        choices=("scenario", "contact", "mid_stance"),
    ),
    ParamSpec("real_time_factor", 1.0, "sim seconds per wall second (realtime)", (0.01, 100.0)),
    ParamSpec(
        "realtime_priority",
        0,
        "realtime only: run this process's threads with SCHED_FIFO at this priority while "
        "walking (0: the normal scheduler; needs root or CAP_SYS_NICE)",
        (0, 99),
    ),
    *TIME_SCALE,
    FOOT_MASS,
    SENSOR_NOISE,
    ParamSpec("seed", 0, "seed of the sensor noise", (0, 2**31 - 1)),
    *STEP_LIMITS,
    ParamSpec(
        "max_hip_torque", 100.0, "largest |hip torque| accepted, in units of m g l", (0.0, 1e6)
    ),
    ParamSpec(
        "max_impulse",
        0.5,
        "largest total |impulse| of the disturbances accepted for one step (they add up)",
        (0.0, 10.0),
    ),
    ParamSpec(
        "disturbance_max_steps_ahead",
        100,
        "a disturbance 'at step k' is accepted only for k at most this many steps after the last "
        "mid-stance (and not after the run's last step)",
        (1, MAX_STEPS),
    ),
    ParamSpec("marker_rate_hz", 30.0, "marker updates per sim second (0: none)", (0.0, 1000.0)),
    ParamSpec(
        "command_timeout_s",
        2.0,
        "lockstep: wall seconds to wait for a torque or step command; then the rest of "
        "that step goes on its swing plan's feed-forward (no torque) or passive (no step "
        "command: zero hip torque, no push-off) (0: wait forever)",
        (0.0, 3600.0),
    ),
    ParamSpec(
        "recorder_lag_ticks",
        500,
        "lockstep: pause while the recorder (recorder_node) has written /clock more than this "
        "many ticks behind; keep it below the recorder's queue_depth (0: do not pace)",
        (0, qos.LOCKSTEP_DEPTH),
    ),
    ParamSpec("wait_for_nodes", [""], "node names that must be up before step 0"),
    ParamSpec(
        "recorder_node",
        "",
        "if set, wait until this node subscribes to every topic of the waited-for nodes",
    ),
    ParamSpec(
        "start_timeout_s",
        60.0,
        "give up if the graph is not up by then; lockstep: also how long to wait for each "
        "controller's first answer before its step goes on passive",
        (0.1, 3600.0),
    ),
    ParamSpec("exit_when_done", True, "exit after the last step (status 0, 3 if it fell)"),
    ParamSpec(
        "on_fall",
        "stop",
        "stop: end the run (status 3); reset: restart at the gait of the current slope",
        choices=("stop", "reset"),
    ),
    ParamSpec(
        "ack_every_ticks",
        1000,
        "lockstep: every this many ticks wait until every subscriber (the recorder) has "
        "acknowledged the joint states, /clock and markers; at most their history depth, so "
        "a slow reader loses nothing (0: never wait)",
        (0, qos.LOCKSTEP_DEPTH),
    ),
)


#: swing_controller_node
SWING_CONTROLLER = (
    ParamSpec(
        "torque_limit", 50.0, "largest |hip torque| commanded, in units of m g l", (1e-3, 1e6)
    ),
    ParamSpec(
        "correction_horizon",
        0.2,  # = swing_control.DEFAULT_CORRECTION_HORIZON (that module loads numba)
        "time over which a tracking error is removed, in units of sqrt(l/g) (see core docs)",
        (1e-3, 10.0),
    ),
    ParamSpec(
        "aim_strike",
        True,
        "in the last two ticks, aim the strike at the commanded angle with the model",
    ),
    ParamSpec(
        "swing_planner",
        "clearance",  # = swing_constraint.DEFAULT_PLANNER (the scenario's, via the launch overlay)
        "clearance: the swing constraint that keeps the foot above the ground; cubic: the paper's",
        choices=("clearance", "cubic"),
    ),
    *TIME_SCALE,
    FOOT_MASS,
    *STEP_LIMITS,
)


#: dclf_controller_node
DCLF_CONTROLLER = (
    SCENARIO,
    ParamSpec(
        "lambda",
        0.5,
        "DCLF convergence rate: V_{k+1} = (1 - lambda) V_k (eq. 13); may be changed while running",
        (0.001, 0.999),
        dynamic=True,
        from_scenario=lambda scn: scn.lambda_,
    ),
    *STEP_LIMITS,
    ParamSpec("flat_slope_threshold_rad", 0.0005, "at or below: push-off regime", (0.0, 0.3)),
    ParamSpec(
        "regime_from_reference",
        True,
        "take the regime (step_length | push_off) from the gait reference (the robust walker); "
        "false: from the slope estimate and flat_slope_threshold_rad (the paper's walker)",
        from_scenario=lambda scn: scn.reference == "robust",
    ),
    ParamSpec(
        "contact_slope_tolerance_rad",
        0.001,
        "push-off at contact: re-plan it (eq. R1) when the ground measured there differs from "
        "the step command's by more than this",
        (0.0, 0.3),
    ),
    ParamSpec(
        "vertical_speed_min",
        0.02,
        "push-off at contact: least |theta'| left when the new stance leg passes the vertical "
        "(eq. R2; 0: no floor)",
        (0.0, 1.0),
    ),
)


#: gait_supervisor_node
GAIT_SUPERVISOR = (
    SCENARIO,
    ParamSpec(
        "reference_mode",
        "robust",
        "robust: eq. 21 with the regime held near the flat threshold (the default walker); "
        "eq21: fit of eq. 21; exact: passive fixed point of the estimated slope; fixed",
        choices=REFERENCE_MODES,
        from_scenario=lambda scn: scn.reference,
    ),
    ParamSpec(
        "theta_dot_ref_fixed",
        0.0,
        "reference for reference_mode fixed (0: the passive gait of the start slope)",
        (-2.0, 0.0),
        from_scenario=lambda scn: scn.theta_dot_ref if scn.theta_dot_ref is not None else 0.0,
    ),
    ParamSpec(
        "slope_change_threshold_rad", 0.002, "estimate change that is a transition", (1e-6, 0.3)
    ),
    ParamSpec("disturbance_threshold", 0.005, "|theta' - ref| that is a disturbance", (1e-6, 1.0)),
    ParamSpec(
        "flat_slope_threshold_rad",
        0.0005,
        "at or below: nominal gait, push-off",
        (0.0, 0.3),
    ),
    ParamSpec(
        "regime_hysteresis_rad",
        0.0005,
        "robust: keep the current regime while the estimate is this close to the flat threshold",
        (0.0, 0.3),
    ),
)


#: slope_estimator_node
SLOPE_ESTIMATOR = (
    SCENARIO,
    ParamSpec(
        "initial_slope_rad",
        0.0,
        "prior slope (rad, > 0 downhill)",
        (-0.3, 0.3),
        from_scenario=lambda scn: scn.terrain.slope_at_step(0),
    ),
    ParamSpec("initial_variance", 1e-2, "prior variance (rad^2)", (1e-14, 1.0)),
    ParamSpec("process_variance", 1e-8, "random-walk variance per step (rad^2)", (1e-16, 1.0)),
    ParamSpec(
        "measurement_variance",
        0.0,
        "variance of one strike measurement (rad^2); 0: from sensor_noise_std_rad",
        (0.0, 1.0),
    ),
    ParamSpec("gate_sigma", 4.0, "innovation gate for slope changes (std devs)", (0.5, 100.0)),
    SENSOR_NOISE,
)


#: recorder_node
RECORDER = (
    ParamSpec("bag_path", "", "bag directory to create (must not exist or be empty)"),
    ParamSpec("topics", [""], "topics to record (empty: every topic)"),
    ParamSpec(
        "exclude_topics",
        ["/rosout"],
        "topics never recorded (/rosout: rcl stamps log messages in wall time, every other "
        "stamp of the bag is sim time)",
    ),
    ParamSpec(
        "scenario",
        "",
        "scenario file (or shipped name) stored in the bag ('': the one the sim node walks)",
    ),
    ParamSpec("discovery_period_s", 0.5, "how often to look for new topics", (0.01, 60.0)),
    ParamSpec("flush_period_s", 0.5, "flush to disk at least this often (wall)", (0.01, 60.0)),
    ParamSpec(
        "flush_sim_period_s", 0.5, "flush whenever /clock advanced this much", (0.01, 3600.0)
    ),
    ParamSpec("queue_depth", 1000, "subscription queue per topic", (1, 1_000_000)),
    ParamSpec(
        "keep_all_topics",
        ["/walker/disturbance"],
        "reliable topics read with KEEP_ALL: a publisher faster than the recorder is held back "
        "(its publish blocks or fails) instead of its messages being dropped; not for the sim's "
        "per-tick topics, whose publish must not fail (the sim paces itself on the recorder)",
    ),
    ParamSpec("record_parameters", True, "store every node's parameters in the bag"),
)
