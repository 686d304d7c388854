# Loads that come and go: 3 kg at 7.65 s, then 3 kg more (6 kg in all) at 15.3 s (mid-step).
base: base/events
description: "Events: 3 kg, then 6 kg in all"
duration: 24.0
load:
  events:
    - {time: 7.65, mass_kg: 3.0}
    - {time: 15.3, mass_kg: 6.0}
