# The lever arm is the hand height, not Z_c: the hands held lower (ShoulderPitch
# 1.3 rad; the cart's handle further back so the rear wheels clear the toes).
# The shift before the trigger follows −mu·m·z_hand/Mc (metric
# predicted_zmp_offset_x_hand_m), not −mu·m·Zc/Mc; the compensation here uses
# the hand height (see fig8_hands_low_zc.yaml for the paper's form).
base: fig8_experiment
description: "Multibody: hands at 0.2245 m, shift follows the hand height; hand-height compensation; estimated mass, realistic sensors"
multibody: {shoulder_pitch: 1.3}
cart: {handle_offset_x: -0.28}
preview: {lever_arm: {source: hand_height}}
