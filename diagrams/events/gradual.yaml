# Loads that come and go: 5 kg put on gradually, linearly over 2 s from 7.65 s.
base: base/events
description: "Events: 5 kg over 2 s from 7.65 s"
duration: 18.0
load:
  events:
    - {time: 7.65, mass_kg: 5.0, ramp: 2.0}
