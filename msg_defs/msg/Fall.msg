# The walker left the admissible region (paper eq. 9) or the hip reached the ground.
std_msgs/Header header
uint32 step
float64 time_dimensionless    # sim time in units of sqrt(l/g) (the header stamp: the same in s)
string reason                  # fell_backward | flight | no_heel_strike
float64 theta                  # stance-leg angle (rad)
float64 theta_dot              # stance-leg rate, units of sqrt(g/l)
