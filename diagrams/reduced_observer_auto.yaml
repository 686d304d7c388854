# The whole loop of the paper on the reduced model: the force observer sees
# only noisy measurements (2 mm ZMP noise, 0.5 mm CoM noise, 0.05 m/s² on the
# acceleration), the mass estimator averages 4 whole steps against the
# empty-cart baseline, and the gain scheduler triggers by itself once three
# consecutive estimates agree, blending the interpolated gains in.
base: base/reduced
description: "Observer + estimator + automatic trigger on the reduced model"
duration: 20.0
random_seed: 1
load: {mass_kg: 5.0, time: 6.5}
reduced: {zmp_noise: 0.002, com_noise: 0.0005, acc_noise: 0.05}
scheduler: {mode: interpolate, trigger: auto}
