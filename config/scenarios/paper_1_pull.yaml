# Paper sec. 4, scenario 1 (pull): downhill slope 0.009, a pull at the first mid-stance.
name: paper_1_pull
steps: 30
lambda: 0.5
slope: 0.009
disturbances:
  - {step: 0, impulse: -0.025}
reference: fixed
control: dclf
swing_planner: cubic
