# The prior, the variances and the gate are core fields (SlopeEstimatorParams) and take their
# declared defaults (docs/nodes.md, column "declared in"); set one here only to change it.
/**/slope_estimator:
  ros__parameters:
    measurement_variance: 0.0   # 0: from sensor_noise_std_rad
