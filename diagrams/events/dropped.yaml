# Loads that come and go: a 5 kg box dropped onto the deck from 3 cm at 7.65 s (real contact and impact).
base: base/events
description: "Events: 5 kg box dropped at 7.65 s"
duration: 16.0
load:
  events:
    - {time: 7.65, mass_kg: 5.0, drop: true, drop_height: 0.03}
