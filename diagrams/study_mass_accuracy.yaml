# `cartpush-drake study mass-accuracy`: how well the load is estimated
# from the FSRs, the IMU and the joint encoders alone. The study runs this
# scenario once per load (0-8 kg) and floor (flat, carpet), overriding
# load.mass_kg, floor.kind, random_seed and robot.mu (the floor's
# coefficient), and again on flat ground with random ±10 % FSR gain errors
# (sensors.fsr.gain_error_range: 0.1).
#
# Walk: the settings that carry 8 kg (fig8_8kg.yaml: ZMP reference 30 mm
# ahead of the ankle, lower hands ShoulderPitch 1.2, 2 cm steps), used for
# every load so that the runs differ only by the load. The load is put on at
# a step boundary (5.4 s), after five empty-cart steps; the default robot
# side's change detector estimates it step by step. No compensation
# (scheduler.trigger: none): the study measures the estimator, not the
# controller.
#
# Sensors: the NAO preset (cartpush_drake/presets.py: the NAO figures where
# known, else sizes typical of such sensors).
description: "mass-accuracy study: 4-step estimate after a 4-step baseline, default sensor errors"
duration: 10.7
random_seed: 10
load: {mass_kg: 5.0, time: 5.4}
walk: {step_length: 0.02, zmp_forward_offset: 0.03}
multibody: {shoulder_pitch: 1.2}
scheduler: {trigger: none}
