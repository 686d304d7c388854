# Paper Fig. 5: walking with the empty cart, then 5 kg put on the cart (at
# 22 s on the real robot; here at 7.65 s, a step boundary, to keep the run
# short). No compensation: the local ZMP moves back by mu·m·z_hand/Mc.
profile: paper
description: "Multibody Fig. 5: 5 kg added at 7.65 s, no compensation, realistic sensors"
duration: 16.0
load: {mass_kg: 5.0, time: 7.65}
scheduler: {trigger: none}
