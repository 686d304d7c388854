# Sensor fault: the gyrometer drifts by 0.01 rad/s per s on each axis from 5 s.
# Nothing on the estimation side integrates the gyro (the orientation is the
# IMU's fused attitude), so only angular_velocity shows it; the sensor-health
# monitor (fault detection on) flags it against the orientation.
base: base/faults
description: "Sensor fault: gyro drift 0.01 rad/s per s from 5 s; 5 kg at 7.65 s, estimated mass, realistic sensors, fault detection on"
sensors:
  faults:
    - {sensor: imu_gyro, kind: drift, start: 5.0, size: 0.01}
