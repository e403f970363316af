# The swing foot of step `step` has touched the ground: both feet are down and the impact (eq. 6-8)
# waits, in lockstep, for this step's push-off answer (walker_msgs/PushOff). The measured fields
# are what a robot has just before the impact (with the sim's sensor noise): the same hip angle
# and stance-leg angle to gravity as the FootStrike that follows, and the stance-leg rate.
std_msgs/Header header
uint32 step
float64 time_dimensionless          # sim time in units of sqrt(l/g) (the header stamp: the same in s)
float64 phi_before                   # measured inter-leg angle (rad, < 0)
float64 stance_angle_to_gravity      # measured stance-leg angle to gravity (rad)
float64 theta_dot_before             # measured stance-leg rate theta'- (dimensionless)
float64 push_off_planned             # the push-off of this step's mid-stance command (the fallback)
float64 phi_before_true              # the simulator's exact phi- (for analysis only)
