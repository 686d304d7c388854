# Loads that come and go: the cart starts with 5 kg on it; the estimator knows the empty cart from
# calibration.json, made on the same robot (sensors, walk) with another seed
# (the calibration walk's is the scenario's + 1: 8; this run's is 7) by
#   cartpush-drake calibrate events/empty_60s --duration 15 --out
#   diagrams/events/calibration.json
base: base/events
description: "Events: cart loaded from t = 0, calibration file"
duration: 12.0
estimator: {calibration_file: calibration.json}
load:
  events:
    - {time: 0.0, mass_kg: 5.0}
