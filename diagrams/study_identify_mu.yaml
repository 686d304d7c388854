# `cartpush-drake study identify-mu` (the paper's Fig. 3): three runs
# with known loads per floor (flat: 3, 5, 7 kg; carpet: 1, 2, 3 kg — the
# carpet's drag makes heavier loads fall without compensation), from which
# the rolling coefficient is fitted by least squares (the paper chose it by
# eye). The study overrides load.mass_kg, floor.kind and random_seed per run.
# Walk, windows and sensors are those of study_mass_accuracy.yaml.
base: study_mass_accuracy
description: "identify-mu study (Fig. 3): mu by least squares from three known loads"
