# Paper sec. 4, scenario 1: downhill slope 0.009, a push at the first mid-stance; the DCLF walker
# returns to the passive gait's mid-stance velocity. Try --lambda 0.2 / 0.7 and --passive.
name: paper_1_push
steps: 30
lambda: 0.5
slope: 0.009
disturbances:
  - {step: 0, impulse: 0.03}
reference: fixed
control: dclf
swing_planner: cubic
