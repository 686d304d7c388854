# Base of the sensor-fault scenarios (diagrams/faults/): the Fig. 8 protocol
# (5 kg at T0 = 7.65 s, the controller given the estimate at T0 + 5 s) for 20 s
# with the default robot side, whose FSR fault detection is on.
duration: 20.0
load: {mass_kg: 5.0, time: 7.65}
scheduler: {trigger: time, trigger_time: 12.65}
