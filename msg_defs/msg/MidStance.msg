# The stance leg is normal to the slope (theta = 0): the walker's step-to-step section.
# Published by sim_node after any disturbance scheduled for this step was applied.
std_msgs/Header header        # stamp: sim time of the event (physical seconds)
uint32 step                   # k, 0 for the first mid-stance
uint64 tick                   # control tick during which the event happened
float64 time_dimensionless   # sim time in units of sqrt(l/g), full precision (the header stamp: the same in s)
float64 theta_dot             # measured stance velocity theta'_k (dimensionless, < 0 forward)
float64 phi                   # measured inter-leg angle at mid-stance (rad)
float64 phi_dot               # measured inter-leg angular velocity (dimensionless)
float64 impulse_applied       # hip impulse applied at this mid-stance (M sqrt(g l)), 0 if none
float64 theta_dot_true        # the simulator's exact theta'_k (for analysis only)
float64 hip_work_last_step    # hip work over the step that ended here (see core energy.py), 0 at step 0
uint32 late_ticks            # realtime: ticks since the previous mid-stance whose hip torque answer was late (the plan's torque was applied); 0 in lockstep
