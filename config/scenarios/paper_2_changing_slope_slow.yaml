# Paper sec. 4, scenario 2: the slope changes every 5 steps from 0.001 to 0.040 rad;
# lambda = 0.5, initial mid-stance velocity -0.1. The supervisor moves the reference to
# the passive-like gait of each new slope (eq. 21).
name: paper_2_changing_slope_slow
steps: 45
lambda: 0.5
slope_profile:
  - {from_step: 0, slope: 0.001}
  - {from_step: 5, slope: 0.005}
  - {from_step: 10, slope: 0.01}
  - {from_step: 15, slope: 0.015}
  - {from_step: 20, slope: 0.02}
  - {from_step: 25, slope: 0.025}
  - {from_step: 30, slope: 0.03}
  - {from_step: 35, slope: 0.035}
  - {from_step: 40, slope: 0.04}
initial: {theta_dot_mid: -0.1}
reference: eq21
control: dclf
swing_planner: cubic
