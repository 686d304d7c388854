# Fig. 8 protocol on a uniform 5° uphill (floor.kind: incline: robot and cart
# on the slope, gravity tilted by θ in the slope's frame): 3 kg put on the
# cart at T0 = 7.65 s, estimated by eq. (3) with the slope,
# m = ΔF̄ / (mu g cos θ + g sin θ + Δā), over 4-step windows against the
# empty-cart baseline (the first window), and compensated automatically when
# the estimate is stable (the hand-height lever arm). The robot knows the
# planned slope (observer, estimator, ZMP reference offset, IMU gravity).
# Sensors: realistic, the errors of fig8_experiment.yaml.
#
# The knees are bent more than on flat ground (torso_height 0.30 m instead of
# 0.3128 m): 3 kg on a 5° uphill needs a push of 6.8 N (as 8.5 kg on flat
# ground), and once compensated the CoM sits ≈ 51 mm uphill of the ZMP
# (Z_c tan θ + z_h (m_cart tan θ + m (mu + tan θ)) / M_c). With the default
# stance the torso is then up to 97 mm ahead of the trailing sole in double
# support and the hip-ankle distance reaches 0.2033 m, the straight leg's
# 0.2029 m: the knee locks, hip pitch and shoulder pitch saturate at every
# step and the estimate drifts to +10-15 % after the trigger (measured). With
# 0.30 m the distance stays at 0.194 m and no joint saturates.
description: "Multibody: 3 kg on the cart walking up a uniform 5° incline, estimated, automatic trigger, realistic sensors"
model: multibody
duration: 20.0
load: {mass_kg: 3.0, time: 7.65}
floor: {kind: incline, slope_deg: 5.0}
walk: {step_length: 0.03, zmp_forward_offset: 0.015}
multibody: {torso_height: 0.30}
preview: {lever_arm: {source: hand_height}}
scheduler:
  mode: interpolate
  trigger: auto
  mass_source: estimate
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
