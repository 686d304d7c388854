# The paper's maximum load, 8 kg, compensated at the load time (given mass).
# The third walking experiment's settings: ZMP reference 30 mm ahead of the
# ankle, lower hands (ShoulderPitch 1.2), 2 cm steps; 40 s.
description: "Multibody: 8 kg compensated at the load, 40 s"
model: multibody
duration: 40.0
load: {mass_kg: 8.0, time: 7.65}
walk: {step_length: 0.02, zmp_forward_offset: 0.030}
multibody: {shoulder_pitch: 1.2}
preview: {lever_arm: {source: hand_height}}
scheduler:
  trigger: time
  trigger_time: 7.65
  mass_source: given
  given_mass_kg: 8.0
