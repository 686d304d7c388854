# Paper Fig. 7(c): full compensation: the gains for 5 kg and the friction offset
# mu·m·Zc/Mc, blended in over the scheduler's ramp.
base: base/fig7
description: "Fig. 7c: full compensation"
scheduler: {compensate_friction: true, compensate_inertia: true}
