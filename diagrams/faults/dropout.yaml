# Sensor fault: two bursts in which no FSR and no IMU reading is updated (the
# last values held), 0.5 s at 10 s and 0.3 s at 11.5 s, both in the loaded
# steps the estimator averages after the load (7.65 s).
base: base/faults
description: "Sensor fault: every FSR and the IMU held for 0.5 s at 10 s and 0.3 s at 11.5 s; 5 kg at 7.65 s, estimated mass, realistic sensors, fault detection on"
sensors:
  faults:
    - {sensor: all, kind: dropout, start: 10.0, size: 0.5}
    - {sensor: all, kind: dropout, start: 11.5, size: 0.3}
