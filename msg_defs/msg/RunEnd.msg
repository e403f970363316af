# The simulator has ended its run. Published once, latched (EVENTS QoS): every node of the run
# ends on it (the recorder first takes what is still queued), unless its exit_on_run_end is false.
std_msgs/Header header         # stamp: sim time at the end (s)
uint32 steps                   # mid-stances walked
uint64 ticks                   # control ticks simulated
int32 status                   # the simulator's exit status (walker_ros/exit_codes.py: 0 done, 3 fell)
string reason                  # why it ended, in words
