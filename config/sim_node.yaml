# The limits of what the simulator accepts (torque, impulse, step limits), command_timeout_s and
# on_fall are core fields and take their declared defaults (docs/nodes.md, column "declared in");
# set one here only to change it.
/**/sim:
  ros__parameters:
    mode: lockstep              # lockstep | realtime
    push_off_timing: scenario   # contact | mid_stance | scenario (its 'push_off'; default walker: contact)
    real_time_factor: 1.0       # realtime only
    realtime_priority: 0        # realtime only: SCHED_FIFO priority of the process (0: off)
    seed: 0
    marker_rate_hz: 30.0
    wait_for_nodes: [slope_estimator, dclf_controller, swing_controller, gait_supervisor]
    recorder_node: recorder
    start_timeout_s: 60.0
    exit_when_done: true
    ack_every_ticks: 1000       # back-pressure (<= the 2000-deep history): the recorder never loses a tick
    recorder_lag_ticks: 500     # lockstep: pause while the recorder is this far behind (< its queue_depth)
