# Fig. 8 with the automatic trigger: the gain scheduler switches by itself
# once three consecutive 4-step estimates agree within 0.3 kg, blending the
# interpolated gains in over 1.5 s. Compensation with the hand-height lever
# arm (preview.lever_arm.source: hand_height, the robot's nominal hand height).
description: "Multibody Fig. 8, automatic trigger when the estimate is stable"
model: multibody
duration: 30.0
load: {mass_kg: 5.0, time: 7.65}
walk: {step_length: 0.03, zmp_forward_offset: 0.015}
preview: {lever_arm: {source: hand_height}}
scheduler:
  mode: interpolate
  trigger: auto
  mass_source: estimate
