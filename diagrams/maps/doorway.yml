# A wall with a doorway 0.6 m wide (the cart is 0.24 m wide, the robot about
# 0.3 m) and a room to the left beyond it, for `cartpush-drake plan` (a map
# file, not a scenario). World frame: x forward from the robot's start, y
# left [m]. Goal used by the tests: (1.8, 0.9, 90 deg): through the doorway,
# then a 90 deg left turn.
area: {x_min: -0.5, x_max: 2.6, y_min: -1.2, y_max: 1.8, name: room}
floor: {kind: flat}
obstacles:
  - {x_min: 1.0, x_max: 1.1, y_min: -1.2, y_max: -0.3, name: wall (right of the door)}
  - {x_min: 1.0, x_max: 1.1, y_min: 0.3, y_max: 1.8, name: wall (left of the door)}
