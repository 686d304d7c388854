# The base scenario of `cartpush-drake feasibility` (cartpush_drake.feasibility):
# the Fig. 8 protocol for heavy loads (the empty cart, then a load put on at a
# step boundary at 7.65 s), pushed for 20 s with the compensation on: the change
# detector finds the load and the scheduler blends the estimated mass in
# (interpolated gains, clamped to the 0-8 kg table). Realistic sensors (the
# default errors of study_mass_accuracy.yaml). The map's cells override
# floor.rolling_coefficient, floor.slope_deg (a uniform incline under robot
# and cart), walk.step_length and load.mass_kg; the controller's and the
# estimator's mu are set to the cell's C_rr (a known floor: identify-mu gives
# it to a few per cent).
description: "Feasibility map base: 20 s push, load at 7.65 s, estimated mass, change trigger, realistic sensors"
model: multibody
duration: 20.0
load: {mass_kg: 5.0, time: 7.65}
floor: {kind: incline, slope_deg: 0.0, rolling_coefficient: 0.07}
walk: {step_length: 0.03, zmp_forward_offset: 0.030}
# Knees bent more than on flat ground (torso 0.29 m above the soles, not
# 0.3128 m): the compensated CoM leans up to ~6 cm ahead of the ZMP on the
# steep, heavy cells, and with straighter legs the trailing knee locks there.
multibody: {shoulder_pitch: 1.2, torso_height: 0.29}
preview: {lever_arm: {source: hand_height}}
scheduler: {mode: interpolate, trigger: change, mass_source: estimate, ramp_duration: 2.0,
            ramp_reference_kg: 4.0}
observer: {lever_arm: {source: hand_height}, estimate: kalman}
estimator: {mode: changes, skip_steps: 0, window_steps: 4, change_threshold_kg: 0.4,
            max_mass_kg: 12.0}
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
