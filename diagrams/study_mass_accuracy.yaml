# `cartpush-drake study mass-accuracy`: how well the load is estimated
# from the FSRs, the IMU and the joint encoders alone. The study runs this
# scenario once per load (0-8 kg) and floor (flat, carpet), overriding
# load.mass_kg, floor.kind, random_seed and estimator.friction_coefficient
# (the floor's coefficient), and again on flat ground with random ±10 % FSR
# gain errors (sensors.fsr.gain_error_range: 0.1).
#
# Walk: the settings that carried 8 kg (fig8_8kg.yaml:
# ZMP reference 30 mm ahead of the ankle, lower hands ShoulderPitch 1.2 ->
# hands 0.229 m high, 2 cm steps), used for every load so that the runs differ
# only by the load. The load is put on at a step boundary (5.4 s) after the
# 4-step empty-cart baseline (2.4-5.4 s); the 4-step estimate window starts at
# the first step boundary 1.5 s after the load (7.65-10.65 s). No compensation:
# the study measures the estimator, not the controller.
#
# Default sensor errors ("realistic"): the NAO figures where known, else
# assumed sizes typical of such sensors:
# * FSRs: 0.3 N Gaussian noise per sensor, +1 N bias on LFsrFL (one biased
#   FSR), 0.025 N quantisation (assumed: a 10-bit reading over the 0-25 N range;
#   no NAO figure found), readings may go negative (no clipping).
# * IMU: accelerometer 0.05 m/s² noise and 0.05 m/s² bias per axis, gyro
#   0.01 rad/s noise, orientation 0.1° noise and a 0.25° roll / 0.5° pitch bias.
# * Joint encoders: 12-bit magnetic rotary encoders, 2π/4096 rad = 0.088°.
# * In-air FSR tare (sensors.tare): each sensor's mean reading during the
#   middle 60 % of its foot's planned swings is subtracted.
description: "mass-accuracy study: 4-step estimate after a 4-step baseline, default sensor errors"
model: multibody
duration: 10.7
random_seed: 10
load: {mass_kg: 5.0, time: 5.4}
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
