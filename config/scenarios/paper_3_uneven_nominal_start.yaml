# Scenario 3 of the paper's sec. 4 (uphill -0.03 -> flat 0 -> downhill 0.03 rad, push-off on flat
# and uphill ground, lambda = 0.5) started on the uphill nominal gait, without the initial
# disturbance of the paper's Fig. 15 (paper_3_uneven.yaml has it).
name: paper_3_uneven_nominal_start
steps: 30
lambda: 0.5
slope_profile:
  - {from_step: 0, slope: -0.03}
  - {from_step: 10, slope: 0.0}
  - {from_step: 20, slope: 0.03}
reference: eq21
control: dclf
swing_planner: cubic
