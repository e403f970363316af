# The gait supervisor's reference for step `step`.
std_msgs/Header header
uint32 step
string mode                    # tracking | rejecting_disturbance | gait_transition
float64 theta_dot_ref          # reference mid-stance velocity (dimensionless)
float64 phi_ref                # the reference gait's step angle (rad, < 0)
float64 slope_ref              # slope the reference was made for (rad)
string regime                  # step_length (downhill) | push_off (flat and uphill)
string reason
