# Reference: fig8_experiment.yaml with IDEAL sensors (no noise, bias or
# quantisation), to compare against the realistic sensors.
base: fig8_experiment
description: "Multibody Fig. 8 with ideal sensors (reference): 5 kg at T0 = 7.65 s, triggered at T0 + 5 s with the estimate"
sensors: {preset: ideal}
