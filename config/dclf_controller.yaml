# The parameters that are core fields (DclfParams: the step limits, push_off_max, the flat-slope
# threshold, the contact tolerances) take their declared defaults (docs/nodes.md, column
# "declared in"), lambda the scenario's; set one here only to change it.
/**/dclf_controller:
  ros__parameters:
    regime_from_reference: true # the robust walker (the launcher sets false for the paper's references)
