# Hip torque for one control tick (zero-order hold over the tick).
std_msgs/Header header
uint64 tick                    # the joint-state tick this answers
uint32 step                    # step whose swing plan produced it
float64 effort                 # dimensionless hip torque (tau of paper eq. 4)
