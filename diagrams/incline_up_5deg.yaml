# The NAO walks 20 s pushing the empty cart up a uniform 5° slope (robot and
# cart on it; floor.kind: incline). The world frame is the slope's frame
# (x along the slope, z its normal) and gravity is tilted by θ. The robot
# knows the planned slope: the observer's moment balance, the estimator, the
# ZMP reference offset (the CoM leans uphill by Z_c tan θ, the cart's weight
# along the slope) and the CoM acceleration's gravity take θ. Walking
# settings and ideal sensors as walk_empty_cart.yaml.
base: walk_empty_cart
description: "Multibody: 20 s walk pushing the empty cart up a uniform 5° incline (ideal sensors)"
duration: 20.0
floor: {kind: incline, slope_deg: 5.0}
