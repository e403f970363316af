# Hip torque for one control tick (zero-order hold over the tick), the answer to the joint state
# of that tick. In lockstep the simulator applies it only if it was computed with what the
# simulator knows the controller must have seen: the swing plan of the current step and whether
# its heel strike has happened (the two tags below).
std_msgs/Header header
uint64 tick                    # the joint-state tick this answers
int32 step                     # step whose swing plan produced it (-1: no plan yet)
bool swing_active              # false once the strike of `step` was seen (torque 0 until next plan)
float64 effort                 # hip torque in N m: tau of paper eq. 4 x m g l (foot_mass_kg, leg_length_m, gravity_m_s2)
