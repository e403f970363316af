# What sim_node did with one walker_msgs/Disturbance request (and with the ones it scheduled,
# again when their mid-stance came): every request gets at least one outcome.
string SCHEDULED=scheduled
string APPLIED=applied
string REFUSED=refused
string DROPPED=dropped
std_msgs/Header header         # stamp: sim time of the decision or of the application
uint64 request_id              # the request's request_id
string status                  # scheduled | applied | refused | dropped (the run ended first)
string reason                  # why refused or dropped ('' otherwise)
float64 impulse                # as requested (M sqrt(g l))
bool at_step                   # requested at a mid-stance (true) or on arrival (false)
uint32 step                    # mid-stance it is applied at; on arrival: the step it fell in
float64 time_dimensionless    # sim time in units of sqrt(l/g) (the header stamp: the same in s)
