# Fig. 8 with the default robot side: no manual trigger; the change detector
# finds the load step by step and the gain scheduler blends the interpolated
# gains of the estimate in (hand-height lever arm, realistic sensors).
description: "Multibody Fig. 8, the default robot side (automatic: the change detector), realistic sensors"
duration: 30.0
load: {mass_kg: 5.0, time: 7.65}
