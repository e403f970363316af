# Every parameter of the swing controller is a core field (SwingControlParams, DclfParams's step
# limits) and takes its declared default (docs/nodes.md, column "declared in"); the launch overlay
# sets the scenario's swing_planner. Set one here only to change it.
/**/swing_controller:
  ros__parameters: {}
