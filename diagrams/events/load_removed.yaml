# Loads that come and go: 5 kg put on at 7.65 s and taken off at 15.3 s.
base: base/events
description: "Events: 5 kg on at 7.65 s, off at 15.3 s"
duration: 24.0
load:
  events:
    - {time: 7.65, mass_kg: 5.0}
    - {time: 15.3, mass_kg: 0.0}
