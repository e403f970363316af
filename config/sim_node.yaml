/**/sim:
  ros__parameters:
    mode: lockstep              # lockstep | realtime
    push_off_timing: scenario   # contact | mid_stance | scenario (its 'push_off'; default walker: contact)
    real_time_factor: 1.0       # realtime only
    realtime_priority: 0        # realtime only: SCHED_FIFO priority of the process (0: off)
    seed: 0
    marker_rate_hz: 30.0
    max_hip_torque: 100.0
    max_impulse: 0.5            # bound on the total |impulse| of one step's disturbances
    disturbance_max_steps_ahead: 100  # a push "at step k" at most this far ahead
    phi_strike_min_rad: -1.0    # step commands outside these limits are rejected
    phi_strike_max_rad: -0.05
    push_off_max: 0.6
    command_timeout_s: 2.0      # lockstep: then the step goes on passive (no torque, no push-off)
    wait_for_nodes: [slope_estimator, dclf_controller, swing_controller, gait_supervisor]
    recorder_node: recorder
    start_timeout_s: 60.0
    exit_when_done: true
    on_fall: stop               # stop | reset
    ack_every_ticks: 1000       # back-pressure (<= the 2000-deep history): the recorder never loses a tick
    recorder_lag_ticks: 500     # lockstep: pause while the recorder is this far behind (< its queue_depth)
