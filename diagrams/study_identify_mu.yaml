# `cartpush-drake study identify-mu` (the paper's Fig. 3): three runs
# with known loads per floor (flat: 3, 5, 7 kg; carpet: 1, 2, 3 kg — the
# carpet's drag, mu = 0.15, makes heavier loads fall without compensation),
# from which the rolling coefficient is fitted by least squares (the paper
# chose it by eye). The study overrides load.mass_kg, floor.kind and
# random_seed per run. Walk, windows and the default sensor errors are those
# of study_mass_accuracy.yaml (see there).
description: "identify-mu study (Fig. 3): mu by least squares from three known loads"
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
