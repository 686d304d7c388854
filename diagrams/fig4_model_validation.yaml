# Paper Fig. 4 (§II-D): the reduced model. NAO walks pushing the cart; 5 kg is
# put on the cart at 4 s; the controller does not compensate. The local ZMP
# moves back by mu·m·Zc/Mc.
base: base/reduced
description: "Fig. 4: reduced model, 5 kg at 4 s, no compensation"
load: {mass_kg: 5.0, time: 4.0}
scheduler: {trigger: none}
