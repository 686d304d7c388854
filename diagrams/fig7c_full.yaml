# Paper Fig. 7(c): full compensation: the gains for 5 kg and the friction offset
# mu·m·Zc/Mc, blended in over 1.5 s. The controller is told
# the true mass at the load time, as in the paper's simulation.
description: "Fig. 7c: full compensation"
model: reduced
duration: 16.0
load: {mass_kg: 5.0, time: 4.0}
scheduler:
  trigger: time
  trigger_time: 4.0
  mass_source: given
  given_mass_kg: 5.0
  compensate_friction: true
  compensate_inertia: true
