# Robot data set of the paper (wheeled robot; Livox Mid-70 10 Hz, 1 beam,
# ADIS16465 at 200 Hz, hardware-synchronized). Noise: the published FF-LINS
# config values (docs/design.md, "Reference values"): arw 0.1 deg/sqrt(h), vrw 0.1
# m/s/sqrt(h), gyro bias 50 deg/h, accel bias 50 mGal (= the imu preset
# `robot`). The data set is private: the extrinsic guess is identity and is
# estimated online (the paper treats it as unknown).
#   balins run SEQ.bag --sensors YOUR_SETUP.yaml \   (docs/sensor_setup.md)
#       --config configs/datasets/robot.yaml --out results/SEQ
model: ba_lins
imu:
  preset: robot
  gravity: 9.80665
lidar:
  min_range: 1.0
  max_range: 250.0
  livox_tag_filter: true
  scan_lines: 1
keyframe:
  max_interval: 0.475
  max_translation: 0.4
  max_rotation_deg: 10
calibration:
  extrinsic: {p: [0, 0, 0], q_wxyz: [1, 0, 0, 0]}
  time_delay: 0.0
