# Base of the paper's Fig. 7 (a-c): the reduced model, the controller told the
# true mass at the load time (5 kg at 4 s), as in the paper's simulation.
base: reduced
load: {mass_kg: 5.0, time: 4.0}
scheduler: {trigger: time, trigger_time: 4.0, mass_source: given, given_mass_kg: 5.0}
