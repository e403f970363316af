# Slope estimate after the heel strike that ends step `step` (-1: the prior).
std_msgs/Header header
int32 step
float64 slope                  # rad, > 0 downhill
float64 variance               # rad^2
float64 measurement            # this strike's geometric measurement (rad), NaN for the prior
bool change_detected           # the innovation gate restarted the filter
