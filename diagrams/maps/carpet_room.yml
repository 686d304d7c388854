# A room with a carpet across the straight way to the goal, for
# `cartpush-drake plan` (a map file, not a scenario). World frame: x forward
# from the robot's start (its feet at x = 0, the cart ahead), y left [m].
# The carpet (C_rr 0.15) carries 6.75 kg with 4 cm steps, 7.25 kg with 3 cm
# and 8.25 kg with 2 cm by the bundled feasibility map; the bare floor (0.07)
# at least 12 kg with every gait.
area: {x_min: -0.5, x_max: 3.6, y_min: -1.5, y_max: 1.5, name: room}
floor:
  kind: flat
  patches:
    - {x_min: 1.2, x_max: 2.0, y_min: -0.6, y_max: 0.6, rolling_coefficient: 0.15, name: carpet}
obstacles: []
