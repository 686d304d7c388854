# A room with a carpet on the straight way to the goal and bare floor around
# it, for a route the robot plans itself and plans again when the load
# changes (`route: {plan: {map: ...}}`; a map file, not a scenario). World
# frame: x forward from the robot's start (its feet at x = 0, the cart ahead),
# y left [m]. The carpet (C_rr 0.15) carries 6.75 kg with 4 cm steps, 7.25 kg
# with 3 cm and 8.25 kg with 2 cm by the bundled feasibility map; the bare
# floor (0.07) at least 12 kg with every gait. The planner keeps 1 kg of
# margin: 7 kg across a carpet of this coefficient did not hold on held-out
# seeds (benchmarks/RESULTS.md, "Planned routes"), so the map is trusted
# 1 kg below what it says.
area: {x_min: -0.5, x_max: 4.6, y_min: -1.5, y_max: 1.5, name: room}
floor:
  kind: flat
  patches:
    - {x_min: 1.6, x_max: 3.2, y_min: -0.3, y_max: 0.3, rolling_coefficient: 0.15, name: carpet}
obstacles: []
planner: {margin_kg: 1.0}
