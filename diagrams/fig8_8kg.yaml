# The paper's maximum load, 8 kg, compensated with the estimated mass when the
# change is detected. The third walking experiment's settings: ZMP reference
# 30 mm ahead of the ankle, lower hands (ShoulderPitch 1.2), 2 cm steps; 40 s.
description: "Multibody: 8 kg, compensated with the estimate when the change is detected, realistic sensors, 40 s"
duration: 40.0
load: {mass_kg: 8.0, time: 7.65}
walk: {step_length: 0.02, zmp_forward_offset: 0.030}
multibody: {shoulder_pitch: 1.2}
