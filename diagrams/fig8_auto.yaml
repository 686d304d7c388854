# Fig. 8 with the automatic trigger: the gain scheduler switches by itself
# once consecutive estimates agree, blending the interpolated gains in; the
# default robot side otherwise (hand-height lever arm, realistic sensors).
description: "Multibody Fig. 8, automatic trigger when the estimate is stable, realistic sensors"
duration: 30.0
load: {mass_kg: 5.0, time: 7.65}
scheduler: {trigger: auto}
