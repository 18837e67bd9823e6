# Estimator options for the simulated HANDHELD sequences (campus_handheld_01,
# park_handheld_01, square_handheld_01: AVIA + BMI088, R3LIVE-like): the same
# as sim_run.yaml plus the stillness thresholds of configs/datasets/r3live.yaml.
# Why: the BMI088's published VRW (1.0 m/s/sqrt(h)) is 0.24 m/s^2 per sample
# at 200 Hz, above FF-LINS's 0.1 m/s^2 accel threshold, so with sim_run.yaml
# the still start is never detected ("initialization never finished").
#   balins run DIR --config configs/sim_run_handheld.yaml --out RESULT
model: ba_lins
window_size: 10
measurement:
  covariance: adaptive       # paper eq. (14); `fixed` uses sigma_eps by eq. (7)
  sigma_eps: 0.02
  point_selection: nearest   # Table VI: nearest | second | middle | furthest
  jacobian: paper            # Table VI: paper | with_plane_terms
optimization:
  first_iterations: 5
  second_iterations: 10
  outlier_chi2: 3.841
calibration:
  estimate_extrinsic: true
  estimate_time_delay: true
initialization:
  accel_std_max: 0.5
  gyro_std_max: 0.02
