# The other way round: the robot is told 6.5 kg and plans the way round the
# carpet of maps/carpet_detour.yml, but the cart carries 2 kg. The change
# estimator weighs it on the planned route's first straight (its lead-in);
# the robot plans again from two steps ahead and takes the short way across
# the carpet with 4 cm steps. Otherwise as route_planned.
base: route_planned
description: "Multibody: a planned route told 6.5 kg (the way round the carpet), 2 kg on the cart: replanned the short way"
load:
  events:
    - {time: 0.0, mass_kg: 2.0}
route:
  plan: {load_kg: 6.5}
