# campus_robot_01 with an accelerometer in-run bias std of 2500 mGal (2.5 mg) instead of the
# ADIS16465 preset's 50 mGal: a bias of the size of a turn-on bias that the in-run process draws.
#   balins simulate --config configs/sim/campus_robot_01_gm2500.yaml --seed 3 --duration 60 --out out/gm2500
name: campus_robot_01_gm2500
duration: 180
scene_file: scenes/campus.yaml
motion: {style: robot, speed: 1.2, still_start: 5, still_end: 2, path: {kind: rounded_rectangle, aspect: 1.5, exponent: 4, wobble: 0.08}}
lidar:
  model: livox_mid70
  mount: {p: [0.20, 0.0, 0.35], q_wxyz: [0.99904822, 0.0, 0.04361939, 0.0]}   # 5 deg nose-down
imu: {preset: robot, rate: 200, axes: FLU, noise: {accel_bias_std_mgal: 2500}}
calibration: {time_delay: 0.0}
