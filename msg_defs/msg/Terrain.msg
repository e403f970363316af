# The true slope under the stance foot (for analysis only; controllers must not use it).
std_msgs/Header header
uint32 step
float64 slope                  # rad, > 0 downhill
