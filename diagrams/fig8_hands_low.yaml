# The lever arm is the hand height, not Z_c: the hands held lower (ShoulderPitch
# 1.3 rad, hands 0.2245 m high; the cart's handle further back so the rear
# wheels clear the toes). The shift before the trigger follows
# −mu·m·z_hand/Mc (metric predicted_zmp_offset_x_hand_m), not −mu·m·Zc/Mc;
# the compensation here uses the hand height (see fig8_hands_low_zc.yaml for
# the paper's form, which over-compensates by mu·m·(Zc − z_hand)/Mc).
description: "Multibody: hands at 0.2245 m, shift follows the hand height; hand-height compensation"
model: multibody
duration: 30.0
load: {mass_kg: 5.0, time: 7.65}
walk: {step_length: 0.03, zmp_forward_offset: 0.015}
multibody: {shoulder_pitch: 1.3}
cart: {handle_offset_x: -0.28}
preview: {lever_arm: {source: hand_height}}
scheduler:
  trigger: time
  trigger_time: 12.65
  mass_source: given
  given_mass_kg: 5.0
