# The NAO walks 30 s pushing the empty cart in full physics (the multibody
# model): the baseline of the paper's experiment. The walking settings:
# 3 cm steps of 0.75 s, the ZMP reference 15 mm ahead of the ankle, stiff
# in-plant PD, hands following the CoM plan; ideal sensors, the default robot side.
description: "Multibody: 30 s walk pushing the empty cart"
duration: 30.0
load: {mass_kg: 0.0, time: 7.65}
sensors: {preset: ideal}
