# `cartpush-drake study slope` (the paper's Fig. 2): the push on flat
# ground and on a 5° ramp, measured in the multibody simulation and predicted
# by F = m (ẍ + mu g cos θ + g sin θ) with the cart's own mass.
#
# The cart carries 2 kg from the start (cart.load_mass; no load event). So that
# the whole cart climbs the ramp while the robot still walks on level ground,
# the handle is long (handle_offset_x -0.5 m: the rear wheels 0.38 m ahead of
# the hands) and the ramp starts at x = 0.75 m, just ahead of the front wheels:
# the rear wheels reach it after ≈ 0.31 m of walking (≈ 12 s at 2 cm per
# 0.75 s step), the robot's toes only after ≈ 0.63 m. The measurement window is
# up to 4 whole steps with all wheels on the ramp (the same times on flat
# ground, where the study sets floor.kind: flat). Walk settings and sensor
# errors as study_mass_accuracy.yaml.
description: "slope study (Fig. 2): push on flat ground and on a 5° ramp, measured and predicted"
model: multibody
duration: 18.0
random_seed: 10
load: {mass_kg: 0.0, time: 5.4}
cart: {handle_offset_x: -0.5, load_mass: 2.0}
floor: {kind: slope, slope_deg: 5.0, slope_start_x: 0.75}
walk: {step_length: 0.02, zmp_forward_offset: 0.03}
multibody: {shoulder_pitch: 1.2}
scheduler: {trigger: none}
observer: {lever_arm: {source: hand_height}, estimate: kalman}
estimator: {window_steps: 4, skip_steps: 1, friction_coefficient: 0.07}
sensors:
  fsr:
    noise_std: 0.3
    bias: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    quantization: 0.025
  imu:
    accel_noise_std: 0.05
    accel_bias: [0.05, 0.05, 0.05]
    gyro_noise_std: 0.01
    orientation_noise_std: 0.0017453292519943296   # 0.1°
    orientation_bias: [0.004363323129985824, 0.008726646259971648, 0.0]   # 0.25° roll, 0.5° pitch
  encoders: {resolution: 0.0015339807878856412}   # 2π/4096 (12 bit)
  tare: {enabled: true, source: plan, swing_margin: 0.2}
