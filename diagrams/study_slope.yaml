# `cartpush-drake study slope` (the paper's Fig. 2): the push on flat
# ground and on a 5° ramp, measured in the multibody simulation and predicted
# by F = m (ẍ + mu g cos θ + g sin θ) with the cart's own mass.
#
# The cart carries 2 kg from the start (cart.load_mass; no load event). So that
# the whole cart climbs the ramp while the robot still walks on level ground,
# the handle is long (handle_offset_x -0.5 m: the rear wheels 0.38 m ahead of
# the hands) and the ramp starts at x = 0.75 m, just ahead of the front wheels:
# the rear wheels reach it after about 0.31 m of walking, the robot's toes only
# after about 0.63 m. The measurement window is up to 4 whole steps with all
# wheels on the ramp (the same times on flat ground, where the study sets
# floor.kind: flat). Walk settings and sensors as study_mass_accuracy.yaml.
base: study_mass_accuracy
description: "slope study (Fig. 2): push on flat ground and on a 5° ramp, measured and predicted"
duration: 18.0
load: {mass_kg: 0.0, time: 5.4}
cart: {handle_offset_x: -0.5, load_mass: 2.0}
floor: {kind: slope, slope_deg: 5.0, slope_start_x: 0.75}
