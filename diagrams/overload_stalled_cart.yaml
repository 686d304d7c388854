# Built to be too heavy: the Fig. 8 protocol on a floor whose rolling
# coefficient (0.6, a cart with braked or sunk wheels) makes the 5 kg load a
# drag the robot cannot give: the cart stops when the load goes on. The run
# must report cart_stalled: true with a warning (and the fall that follows).
description: "Overload: 5 kg on a C_rr 0.6 floor, the cart stalls (cart_stalled, a warning)"
duration: 12.0
load: {mass_kg: 5.0, time: 7.65}
floor: {rolling_coefficient: 0.6}
sensors: {preset: ideal}
