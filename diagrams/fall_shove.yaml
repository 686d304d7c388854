# Built to fail: a hard lateral shove (40 N for 0.1 s) on the torso at 4 s.
# The run must report fell: true with the fall time, and end cleanly with all
# its outputs written.
description: "Multibody: a 40 N lateral shove at 4 s makes the robot fall"
duration: 8.0
load: {mass_kg: 0.0, time: 7.65}
multibody: {shove_time: 4.0, shove_duration: 0.1, shove_force: [0.0, 40.0]}
sensors: {preset: ideal}
