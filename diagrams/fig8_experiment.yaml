# Paper §IV / Fig. 8: walk pushing the empty cart; 5 kg put on the cart at
# T0 = 7.65 s; the observer averages the push over 4 steps (FSR + IMU +
# encoders only, hand-height lever arm, the first 4 steps as the empty-cart
# baseline); at T0 + 5 s the controller is triggered with the *estimated*
# mass, as the paper did by hand. The compensation uses the paper's form
# (push at Z_c) while the hands are lower, so it over-compensates by
# mu·m·(Zc − z_hand)/Mc. Realistic NAO sensors.
profile: paper
description: "Multibody Fig. 8: 5 kg at T0 = 7.65 s, triggered at T0 + 5 s with the estimate, realistic sensors"
duration: 30.0
load: {mass_kg: 5.0, time: 7.65}
scheduler: {trigger: time, trigger_time: 12.65}
