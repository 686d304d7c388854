# Fig. 8 protocol on a uniform 5° uphill (floor.kind: incline: robot and cart
# on the slope, gravity tilted by θ in the slope's frame): 3 kg put on the
# cart at T0 = 7.65 s, estimated by eq. (3) with the slope,
# m = ΔF̄ / (mu g cos θ + g sin θ + Δā), and compensated on the detected
# change (the default robot side, the hand-height lever arm). The robot knows the
# planned slope (observer, estimator, ZMP reference offset, IMU gravity).
# Realistic sensors.
#
# The knees are bent more than on flat ground (torso_height 0.30 m instead of
# 0.3128 m): 3 kg on a 5° uphill needs a push as a much heavier load on flat
# ground, and once compensated the CoM sits uphill of the ZMP by
# Z_c tan θ + z_h (m_cart tan θ + m (mu + tan θ)) / M_c. With the default
# stance the trailing leg straightens in double support and the knee locks;
# the lower torso keeps it bent.
description: "Multibody: 3 kg on the cart walking up a uniform 5° incline, estimated, the default robot side, realistic sensors"
duration: 20.0
load: {mass_kg: 3.0, time: 7.65}
floor: {kind: incline, slope_deg: 5.0}
multibody: {torso_height: 0.30}
