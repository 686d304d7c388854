# Sensor fault: the left foot's rear-right FSR (inner heel) sticks at 5.6 s,
# in the left foot's single support, at the value it read then, and keeps it
# through every swing and stance.
base: base/faults
description: "Sensor fault: l_fsr_rear_right stuck at its 5.6 s value; 5 kg at 7.65 s, estimated mass, realistic sensors, fault detection on"
sensors:
  faults:
    - {sensor: l_fsr_rear_right, kind: stuck, start: 5.6}
