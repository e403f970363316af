# Every parameter of the DCLF node is a core field (DclfParams: lambda, the step limits,
# push_off_max, the flat-slope threshold, the contact tolerances) with its declared default
# (docs/nodes.md, column "declared in"), or a value taken from the scenario (lambda,
# regime_from_reference; the launcher hands them over). Set one here only to change it.
/**/dclf_controller:
  ros__parameters: {}
