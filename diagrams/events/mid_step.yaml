# Loads that come and go: 5 kg put on mid-step (8.0 s, 0.35 s into a step).
base: base/events
description: "Events: 5 kg at 8.0 s, mid-step"
duration: 16.0
load:
  events:
    - {time: 8.0, mass_kg: 5.0}
