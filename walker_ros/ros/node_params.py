"""The parameters of every walker node: name, default, description and allowed range or values
(``params.ParamSpec``). A parameter that is a field of a core dataclass is ``ParamSpec.of`` that
field: its default, range, unit and description are declared there, once (``core.declared``).
Each node declares its table at start (``WalkerNode``); ``<exe> --help``
prints it, and ``config/<node>.yaml`` holds the shipped values. The time scale, the sensor noise
and the step limits are shared by several nodes (``params.py``)."""

from __future__ import annotations

from walker_ros.core.control.dclf import DclfParams
from walker_ros.core.control.gait_supervisor import SupervisorParams
from walker_ros.core.control.slope_estimator import SlopeEstimatorParams
from walker_ros.core.control.swing_params import SwingControlParams
from walker_ros.core.sim.protocol_params import ProtocolParams
from walker_ros.core.sim.scenario import MAX_SEED, MAX_STEPS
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
    ParamSpec("seed", 0, "seed of the sensor noise", (0, MAX_SEED)),  # the scenario's limit
    *STEP_LIMITS,
    ParamSpec.of(ProtocolParams, "max_hip_torque"),
    ParamSpec.of(ProtocolParams, "max_impulse"),
    ParamSpec.of(ProtocolParams, "max_steps_ahead", "disturbance_max_steps_ahead"),
    ParamSpec("marker_rate_hz", 30.0, "marker updates per sim second (0: none)", (0.0, 1000.0)),
    ParamSpec.of(ProtocolParams, "command_timeout_s"),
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
    ParamSpec.of(ProtocolParams, "on_fall"),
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
    ParamSpec.of(SwingControlParams, "torque_limit"),
    ParamSpec.of(SwingControlParams, "correction_horizon"),
    ParamSpec.of(SwingControlParams, "aim_strike"),
    # the scenario's, via the launch overlay:
    ParamSpec.of(SwingControlParams, "planner", "swing_planner"),
    *TIME_SCALE,
    FOOT_MASS,
    *STEP_LIMITS,
)


#: dclf_controller_node
DCLF_CONTROLLER = (
    SCENARIO,
    ParamSpec.of(
        DclfParams, "lambda_", "lambda", dynamic=True, from_scenario=lambda scn: scn.lambda_
    ),
    *STEP_LIMITS,
    ParamSpec.of(DclfParams, "flat_slope_threshold_rad"),
    ParamSpec(
        "regime_from_reference",
        True,
        "take the regime (step_length | push_off) from the gait reference (the robust walker); "
        "false: from the slope estimate and flat_slope_threshold_rad (the paper's walker)",
        from_scenario=lambda scn: scn.reference == "robust",
    ),
    ParamSpec.of(DclfParams, "contact_slope_tolerance_rad"),
    ParamSpec.of(DclfParams, "vertical_speed_min"),
)


#: gait_supervisor_node
GAIT_SUPERVISOR = (
    SCENARIO,
    ParamSpec.of(SupervisorParams, "reference_mode", from_scenario=lambda scn: scn.reference),
    ParamSpec(
        "theta_dot_ref_fixed",
        0.0,
        "reference for reference_mode fixed (0: the passive gait of the start slope)",
        (-2.0, 0.0),
        from_scenario=lambda scn: scn.theta_dot_ref if scn.theta_dot_ref is not None else 0.0,
    ),
    ParamSpec.of(SupervisorParams, "slope_change_threshold_rad"),
    ParamSpec.of(SupervisorParams, "disturbance_threshold"),
    ParamSpec.of(SupervisorParams, "flat_slope_threshold_rad"),
    ParamSpec.of(SupervisorParams, "regime_hysteresis_rad"),
)


#: slope_estimator_node
SLOPE_ESTIMATOR = (
    SCENARIO,
    ParamSpec.of(
        SlopeEstimatorParams,
        "initial_slope_rad",
        from_scenario=lambda scn: scn.terrain.slope_at_step(0),
    ),
    ParamSpec.of(SlopeEstimatorParams, "initial_variance"),
    ParamSpec.of(SlopeEstimatorParams, "process_variance"),
    ParamSpec(
        "measurement_variance",
        0.0,
        "variance of one strike measurement (rad^2); 0: from sensor_noise_std_rad",
        (0.0, 1.0),
    ),
    ParamSpec.of(SlopeEstimatorParams, "gate_sigma"),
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


#: every node's table, by node name (the names of ``stack_params.STACK_NODES``)
TABLES = {
    "sim": SIM,
    "swing_controller": SWING_CONTROLLER,
    "dclf_controller": DCLF_CONTROLLER,
    "gait_supervisor": GAIT_SUPERVISOR,
    "slope_estimator": SLOPE_ESTIMATOR,
    "recorder": RECORDER,
}


def scenario_values(scn) -> dict[str, dict]:
    """The scenario resolved once: for each node, the values its table takes from the scenario
    (each ``ParamSpec.from_scenario``: lambda, the reference mode, the estimator's prior ...).
    The launcher hands them to the nodes as parameters; a node started by hand with only
    ``-p scenario:=FILE`` resolves them itself with the same functions."""
    out = {}
    for node, table in TABLES.items():
        values = {s.name: s.from_scenario(scn) for s in table if s.from_scenario is not None}
        if values:
            out[node] = values
    return out
