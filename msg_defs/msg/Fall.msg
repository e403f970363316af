# The walker left the admissible region (paper eq. 9) or the hip reached the ground.
std_msgs/Header header
uint32 step
float64 time                   # sim time, dimensionless
string reason                  # fell_backward | flight | no_heel_strike
float64 theta
float64 theta_dot
