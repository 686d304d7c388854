# The base scenario of `cartpush-drake feasibility` (cartpush_drake.feasibility):
# the Fig. 8 protocol for heavy loads (the empty cart, then a load put on at
# 7.65 s, a step boundary; the map puts it on at a random phase of the two
# steps after it), pushed for 20 s with the default robot side: the change
# detector finds the load and the scheduler blends the estimated mass in,
# with gains up to 12 kg (the estimator's largest estimate). The map's cells
# override floor.rolling_coefficient, floor.slope_deg (a uniform incline under
# robot and cart), walk.step_length, load.mass_kg and load.time; the robot's
# mu (robot.mu) is set to the cell's nominal C_rr while the plant draws its
# own per run (plant.cart.c_rr_spread, from the run's seed).
description: "Feasibility map base: 20 s push, load at 7.65 s, estimated mass, change trigger, realistic sensors"
duration: 20.0
load: {mass_kg: 5.0, time: 7.65}
floor: {kind: incline, slope_deg: 0.0, rolling_coefficient: 0.07}
walk: {step_length: 0.03, zmp_forward_offset: 0.030}
preview: {table_max_mass_kg: 12.0}
# Knees bent more than on flat ground (torso 0.29 m above the soles, not
# 0.3128 m): the compensated CoM leans far ahead of the ZMP on the steep,
# heavy cells, and with straighter legs the trailing knee locks there.
multibody: {shoulder_pitch: 1.2, torso_height: 0.29}
# The map measures each step length as it is: the gait is not adapted to the
# load here (the adapter reads this map).
adapt: {enabled: false}
