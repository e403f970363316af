# A horizontal impulse at the hip: push > 0 forward, pull < 0, in units of M sqrt(g l).
std_msgs/Header header
float64 impulse
bool at_step                   # true: apply at the mid-stance of `step`, before it is reported
uint32 step
