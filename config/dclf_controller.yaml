/**/dclf_controller:
  ros__parameters:
    lambda: 0.5                 # V_{k+1} = (1 - lambda) V_k; the scenario's 'lambda' overrides
    phi_strike_min_rad: -1.0
    phi_strike_max_rad: -0.05
    push_off_max: 0.6
    flat_slope_threshold_rad: 0.0005
