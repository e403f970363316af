/**/swing_controller:
  ros__parameters:
    kp: 400.0
    kd: 40.0
    torque_limit: 50.0
    exact_discretisation: true
    phi_strike_min_rad: -1.0
    phi_strike_max_rad: -0.05
    push_off_max: 0.6
