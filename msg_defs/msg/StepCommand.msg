# The DCLF controller's command for step `step` (paper eq. 11-13, 16, 18).
std_msgs/Header header
uint32 step
float64 phi_strike             # commanded inter-leg angle at heel strike (rad, < 0)
float64 push_off               # push-off impulse (M sqrt(g l))
float64 theta_dot_mid          # the mid-stance velocity the command answers
float64 theta_dot_ref
float64 theta_dot_target       # theta'_{k+1} with V_{k+1} = (1 - lambda) V_k
float64 dclf_lambda            # the lambda of eq. 13 this command was computed with
float64 theta_dot_predicted    # theta'_{k+1} the map predicts for this command
float64 v_k
float64 v_next_predicted
float64 slope_est              # slope estimate the command was made for (rad)
bool saturated                 # no exact solution within the limits
string regime                  # step_length | push_off
string reason
