# Paper Fig. 7(a): only the cart friction is compensated (ZMP reference offset
# mu·m·Zc/Mc); the gains stay those of the empty cart.
base: base/fig7
description: "Fig. 7a: friction offset only"
scheduler: {compensate_friction: true, compensate_inertia: false}
