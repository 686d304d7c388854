# Base of the paper's Fig. 7 (a-c): the reduced model, the controller told the
# true mass at the load time, as in the paper's simulation.
base: reduced
scheduler: {trigger: time, trigger_time: 4.0, mass_source: given, given_mass_kg: 5.0}
