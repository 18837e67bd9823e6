# Estimator options for the simulated handheld sequences with a SPINNING LiDAR
# (configs/sim/*_spin*.yaml): sim_run_handheld.yaml plus every 4th point of a frame.
# Why: a 360 deg sweep of 32 or 128 rings holds 56 000-64 000 points, 5.6-6.4x a
# Mid-70 frame; all of them cost 7-14x the Mid-70's CPU time per keyframe, and
# on campus_robot_spin32_01 the online extrinsic then drifts 20 cm / 1 deg off
# its (true) guess within 12 s, which every 4th point does not (a likely cause:
# 4x the constraints, read as independent, against the same extrinsic prior).
# Every 4th point: 0.008 m instead of 0.103 m over its first 60 s, at 94
# instead of 203 CPU ms per keyframe (docs/tables.md, "Spinning LiDARs").
#   balins run DIR --config configs/sim_run_handheld_spinning.yaml --out RESULT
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
lidar:
  point_filter_num: 4       # keep every 4th point of each frame (before deskew and association)
