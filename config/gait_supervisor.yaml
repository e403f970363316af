# Every parameter of the gait supervisor is a core field (SupervisorParams) and takes its declared
# default (docs/nodes.md, column "declared in") or the scenario's; set one here only to change it.
/**/gait_supervisor:
  ros__parameters: {}
