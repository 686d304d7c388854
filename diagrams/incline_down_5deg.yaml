# The NAO walks 20 s pushing the empty cart down a uniform 5° slope (robot and
# cart on it; floor.kind: incline, slope_deg -5). The world frame is the
# slope's frame (x along the slope, downhill here; z its normal) and gravity
# is tilted by θ. tan 5° > C_rr = 0.07: the cart rolls downhill by itself, so
# the robot holds it back (a negative push, m (mu g cos θ + g sin θ)) through
# the hands on the handle. The robot knows the planned slope (robot.slope_deg
# left to the floor's): the observer's moment balance, the estimator, the ZMP
# reference offset (the CoM leans back, uphill, by Z_c tan θ) and the CoM
# acceleration's gravity take θ. Walking settings and ideal sensors as
# walk_empty_cart.yaml.
base: walk_empty_cart
description: "Multibody: 20 s walk holding the empty cart back down a uniform 5° incline (ideal sensors)"
duration: 20.0
floor: {kind: incline, slope_deg: -5.0}
