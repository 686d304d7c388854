# A route the robot plans itself and plans again when the load changes. The
# cart starts with 2 kg (the robot is told 2 kg and plans the straight way
# across the carpet of maps/carpet_detour.yml with 4 cm steps); at 7.4 s,
# inside a step, 4.5 kg more is put on. The change estimator finds 6.5 kg,
# which the map (with its 1 kg margin) says the carpet does not carry with
# 4 or 3 cm steps: the robot plans again from a point two steps ahead and
# takes the way round the carpet. The estimator knows the empty cart from
# events/calibration.json (an empty-cart walk of the events robot with
# another seed). Realistic sensors, the default robot side, the cart on
# swivel casters; the run ends at the goal.
base: route_locomanip
description: "Multibody: a planned route (carpet_detour map, goal 4.2 m ahead), 2 kg from the start, +4.5 kg at 7.4 s: replanned round the carpet"
duration: 100.0
estimator: {calibration_file: events/calibration.json}
load:
  events:
    - {time: 0.0, mass_kg: 2.0}
    - {time: 7.4, mass_kg: 6.5}
route:
  waypoints: []
  plan: {map: maps/carpet_detour.yml, goal_x: 4.2, goal_y: 0.0, goal_heading_deg: 0.0, load_kg: 2.0}
  end_at_last_goal: true
