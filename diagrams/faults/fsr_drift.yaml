# Sensor fault: the left foot's front-left FSR (the one biased +1 N) drifts
# by +1 N/s from 5 s (the in-air tare follows it only partly, a mean over
# every in-air sample).
base: base/faults
description: "Sensor fault: l_fsr_front_left drifting +1 N/s from 5 s; 5 kg at 7.65 s, estimated mass, realistic sensors, fault detection on"
sensors:
  faults:
    - {sensor: l_fsr_front_left, kind: drift, start: 5.0, size: 1.0}
