# Paper sec. 4, scenario 3 (Fig. 15): uneven ground, uphill -0.03 -> flat 0 -> downhill 0.03 rad,
# with push-off on flat and uphill ground (nominal human-like gait); lambda = 0.5. As in the
# paper's Fig. 15 the walk starts disturbed, at theta'_0 = -0.5 (the uphill nominal gait's
# mid-stance velocity is about -0.37); paper_3_uneven_nominal_start.yaml starts on that gait.
name: paper_3_uneven
steps: 30
lambda: 0.5
slope_profile:
  - {from_step: 0, slope: -0.03}
  - {from_step: 10, slope: 0.0}
  - {from_step: 20, slope: 0.03}
initial: {theta_dot_mid: -0.5}
reference: eq21
control: dclf
swing_planner: cubic
