# Loads that come and go: a 60 s walk with the empty cart: no event, so no trigger may fire.
base: base/events
description: "Events: 60 s empty walk, no event"
duration: 60.0
