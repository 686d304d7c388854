# Loads that come and go: a 5 kg load at 3.0 s, inside the first steps of the walk (no calibration file).
base: base/events
description: "Events: 5 kg at 3.0 s, no calibration"
duration: 12.0
load:
  events:
    - {time: 3.0, mass_kg: 5.0}
