# Base of the sensor-fault scenarios (diagrams/faults/): 5 kg put on the cart
# at 7.65 s, 20 s, with the default robot side (its fault detection on; the
# change detector finds the load and the scheduler blends the estimate in).
duration: 20.0
load: {mass_kg: 5.0, time: 7.65}
