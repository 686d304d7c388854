# Base of the paper's reduced-model study (§II-D, Fig. 4 and 7): the
# cart-table plant (CartLipmPlant) with the paper's robot-side settings, 4 cm
# steps with the ZMP reference under the ankle, ideal sensors (unused by the
# reduced plant), no load.
profile: paper
model: reduced
duration: 16.0
walk: {step_length: 0.04, zmp_forward_offset: 0.0}
sensors: {preset: ideal}
