# fig8_hands_low.yaml (the hands held lower, ShoulderPitch 1.3 rad) compensated
# with the paper's Z_c form, which over-compensates by mu·m·(Zc − z_hand)/Mc.
base: fig8_hands_low
description: "Multibody: hands at 0.2245 m, shift follows the hand height; compensated with the paper's Z_c form; estimated mass, realistic sensors"
preview: {lever_arm: {source: com_height}}
