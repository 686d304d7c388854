# A heavy load on a planned route with turns: 6.5 kg on the cart from the
# start, and the robot told so. The map (maps/carpet_detour.yml, 1 kg margin)
# says no gait of 4 or 3 cm carries it across the carpet: the robot plans the
# way round, with four 45° turns on 0.4 m arcs, and walks it with the load
# (the cart's heading is steered by the measured handle yaw). Otherwise as
# route_planned.
base: route_planned
description: "Multibody: a planned route told 6.5 kg with 6.5 kg on from the start: the way round the carpet, turns under the load"
load:
  events:
    - {time: 0.0, mass_kg: 6.5}
route:
  plan: {load_kg: 6.5}
