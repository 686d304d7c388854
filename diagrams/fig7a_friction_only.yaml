# Paper Fig. 7(a): only the cart friction is compensated (ZMP reference offset
# mu·m·Zc/Mc); the gains stay those of the empty cart. The controller is told
# the true mass at the load time, as in the paper's simulation.
description: "Fig. 7a: friction offset only"
model: reduced
duration: 16.0
load: {mass_kg: 5.0, time: 4.0}
scheduler:
  trigger: time
  trigger_time: 4.0
  mass_source: given
  given_mass_kg: 5.0
  compensate_friction: true
  compensate_inertia: false
