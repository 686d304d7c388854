# Loads that come and go: 4 kg on the carpet (mu 0.15, the robot told so).
base: base/events
description: "Events: 4 kg at 7.65 s on the carpet"
duration: 16.0
robot: {mu: 0.15}
floor: {kind: carpet}
load:
  events:
    - {time: 7.65, mass_kg: 4.0}
