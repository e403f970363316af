# Parameters every node of the walker stack shares. Loaded first by scripts/walker_stack.sh;
# the per-node files below and the scenario overlay come after it.
/**:
  ros__parameters:
    use_sim_time: false         # true: node clocks follow /clock (one more /clock reader per node)
    control_rate_hz: 200.0      # control ticks per second of sim time
    leg_length_m: 1.0           # l: time scale sqrt(l/g) of the dimensionless model
    gravity_m_s2: 9.81          # g
    sensor_noise_std_rad: 0.0   # sim: joint-angle noise std (velocity 10x); estimator: its variance
