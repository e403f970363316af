/**/swing_controller:
  ros__parameters:
    torque_limit: 50.0
    correction_horizon: 0.2   # sqrt(l/g) units: 64 ms for l = 1 m, g = 9.81
    aim_strike: true
    swing_planner: clearance  # the launch overlay sets the scenario's (clearance | cubic)
    phi_strike_min_rad: -1.0
    phi_strike_max_rad: -0.05
    push_off_max: 0.6
