# A room with a C-shaped carpet (a polygon patch) whose slot holds the
# straight way to the goal, and a triangular rug beside it, for
# `cartpush-drake plan` (a map file, not a scenario). World frame: x forward
# from the robot's start (its feet at x = 0, the cart ahead), y left [m].
# The carpet (C_rr 0.15) carries 6.75 kg with 4 cm steps by the bundled
# feasibility map; its bounding box would cover the whole way and the goal,
# the polygon leaves the slot (y -0.3 to 0.3) of bare floor (0.07).
area: {x_min: -0.5, x_max: 3.6, y_min: -1.5, y_max: 1.5, name: room}
floor:
  kind: flat
  patches:
    - name: carpet
      rolling_coefficient: 0.15
      polygon: [[1.2, 0.3], [3.7, 0.3], [3.7, -0.3], [1.2, -0.3], [1.2, -1.2],
                [3.9, -1.2], [3.9, 1.2], [1.2, 1.2]]
    - name: rug
      rolling_coefficient: 0.3
      polygon: [[0.4, 0.5], [1.0, 0.5], [0.4, 1.3]]
obstacles: []
