# Paper Fig. 7(b): only the load inertia is compensated (the gains and output
# matrix C for 5 kg); no friction offset in the ZMP reference. The controller is told
# the true mass at the load time, as in the paper's simulation.
description: "Fig. 7b: inertia (gains) only"
model: reduced
duration: 16.0
load: {mass_kg: 5.0, time: 4.0}
scheduler:
  trigger: time
  trigger_time: 4.0
  mass_source: given
  given_mass_kg: 5.0
  compensate_friction: false
  compensate_inertia: true
