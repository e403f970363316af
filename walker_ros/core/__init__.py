"""ROS-free core of walker_ros: physics, control law, planner, estimator, supervisor.

Nothing in this package imports ROS; the nodes in ``walker_ros.nodes`` are thin shells around it
and the in-process simulation (``walker_ros.core.closed_loop``) drives exactly the same code.

Units are the simplest walker's dimensionless ones: leg length 1, gravity 1, time in units of
sqrt(l/g), impulses in units of M sqrt(g l). Angles are in radians; the slope ``slope_rad`` is
positive downhill.
"""
