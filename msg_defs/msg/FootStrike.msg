# Heel strike that ends step `step`. The measured fields are what a robot has: the hip angle
# and the stance leg's angle to gravity, just before the strike (with the sim's sensor noise).
std_msgs/Header header
uint32 step
float64 time_dimensionless          # sim time in units of sqrt(l/g) (the header stamp: the same in s)
float64 phi_before                   # measured inter-leg angle just before the strike (rad, < 0)
float64 stance_angle_to_gravity      # measured stance leg angle to gravity before it (rad)
float64 theta_dot_before             # stance velocity before and after (dimensionless)
float64 theta_dot_after
float64 push_off                     # push-off impulse applied (M sqrt(g l))
float64 min_foot_clearance           # leg lengths (see walker_ros.core.sim.hybrid_sim)
float64 max_foot_dip                 # leg lengths below the ground line while ahead, >= 0 (same)
float64 phi_before_true              # the simulator's exact phi- (for analysis only)
float64 min_foot_height              # least swing-foot height over the whole swing, leg lengths (same)
float64 vertex_rad                   # slope change at that stance foot: its slope minus the last (rad)
