# Loads that come and go: 5 kg put on at 7.65 s and taken off at 15.3 s.
# All events scenarios: realistic sensors (the default errors of
# diagrams/study_mass_accuracy.yaml: FSR noise, bias and quantisation, IMU noise
# and biases, 12-bit encoders, in-air FSR tare), the estimated mass, the change
# detector (estimator.mode: changes) and the scheduler re-triggered on every
# confirmed change (scheduler.trigger: change), gains blended in at most
# 2 kg/s (2 s for 4 kg, a quarter of that at least).
description: "Events: 5 kg on at 7.65 s, off at 15.3 s"
model: multibody
duration: 24.0
random_seed: 7
load:
  events:
    - {time: 7.65, mass_kg: 5.0}
    - {time: 15.3, mass_kg: 0.0}
walk: {step_length: 0.03, zmp_forward_offset: 0.015}
preview: {lever_arm: {source: hand_height}}
scheduler: {mode: interpolate, trigger: change, mass_source: estimate, ramp_duration: 2.0,
            ramp_reference_kg: 4.0}
observer: {lever_arm: {source: hand_height}, estimate: kalman}
estimator: {mode: changes, skip_steps: 0, window_steps: 4, change_threshold_kg: 0.4}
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
