# Parameters every node of the walker stack shares. Loaded first by scripts/walker_stack.sh (and
# the launch file); the per-node files below and the launcher's overlay come after it. A node
# ignores a parameter of this section that it does not have (a typo under a node's own name
# still stops that node). Every node runs on sim time by default (use_sim_time true; the
# simulator, which publishes /clock, always false).
/**:
  ros__parameters:
    control_rate_hz: 200.0      # control ticks per second of sim time
    leg_length_m: 1.0           # l: time scale sqrt(l/g) of the dimensionless model
    gravity_m_s2: 9.81          # g
    foot_mass_kg: 0.01          # m: hip torques in N m are tau x m g l (sim and swing controller)
    sensor_noise_std_rad: 0.0   # sim: joint-angle noise std (velocity 10x); estimator: its variance
