# Paper Fig. 7(b): only the load inertia is compensated (the gains and output
# matrix C for 5 kg); no friction offset in the ZMP reference.
base: base/fig7
description: "Fig. 7b: inertia (gains) only"
scheduler: {compensate_friction: false, compensate_inertia: true}
