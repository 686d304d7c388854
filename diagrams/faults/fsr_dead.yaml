# Sensor fault: the left foot's rear-left FSR (outer heel) reads 0 N from 5 s,
# in the last 0.4 s of the estimator's empty-cart baseline (2.4-5.4 s).
base: base/faults
description: "Sensor fault: l_fsr_rear_left dead (reads 0) from 5 s; 5 kg at 7.65 s, estimated mass, realistic sensors, fault detection on"
sensors:
  faults:
    - {sensor: l_fsr_rear_left, kind: dead, start: 5.0}
