# `cartpush-drake study robustness`: the Fig. 8 protocol, held out, on simulated
# worlds that are not the controller's model. The study runs this scenario once
# per load (2, 5, 8 kg) and reporting seed (5000 and up: nothing of the robot
# side was chosen on them; its thresholds were chosen on seeds 1000-1219),
# overriding load.mass_kg, random_seed (the link masses and CoMs, every sensor
# error), load.time (uniform over the gait cycle of two steps from the 7.65 s
# below), plant.floor_seed (one of ten floors, 7000-7009, the cart's rolling
# coefficient drawn from it) and robot.mu (that floor's least-squares fit on
# two runs with known loads and tuning seeds). Run directly, this file is the
# seed-1000 world with the load at the step boundary and mu 0.07.
#
# Protocol: walk with the empty cart, the load put on after the baseline
# (7.65 s), the default robot side (cartpush_drake/presets.py: the change
# detector with the rolling gate, the scheduler re-targeted on the change,
# interpolated gains, the estimate not clamped to the gain table so that the
# study sees the estimator's own error). Walk: the settings that
# carry 8 kg (fig8_8kg.yaml: ZMP reference 30 mm ahead of the ankle, hands
# lower, 2 cm steps), the same for every load. Realistic NAO sensors.
# The walking controller does not compensate the gearbox play
# (multibody.backlash_compensation_rad: 0).
# Plant: the realistic world (plant: {preset: realistic}, sizes and sources in
# cartpush_drake/realism.py and the modules it names).
description: "robustness study: Fig. 8 protocol, randomised plants, realistic sensors"
duration: 24.0
random_seed: 1000
load: {mass_kg: 5.0, time: 7.65}
walk: {step_length: 0.02, zmp_forward_offset: 0.030}
multibody: {shoulder_pitch: 1.2}
plant: {preset: realistic}
