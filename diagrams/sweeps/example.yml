# An example sweep: `cartpush-drake sweep diagrams/sweeps/example.yml --out outputs/sweep`
#
# (A sweep file, not a scenario: its suffix is .yml so that the scenario listings
# and tests, which read every diagrams/**/*.yaml as a scenario, leave it alone.)
#
# Every key but `base` is optional. Overrides name any field of the scenario
# tree by its dotted path (see cartpush_drake/scenario.py: `load.mass_kg`,
# `floor.rolling_coefficient`, `floor.slope_deg`, `walk.step_length`,
# `random_seed`, `duration`, `robot.mu` (what the robot believes of the
# floor), ...); each value is checked against the field's
# type, and every resulting scenario must validate, before anything runs.
#
# 12 multibody runs of 14 s of walking each.

# The base scenario: a bundled name (diagrams/<name>.yaml) or a YAML path,
# relative to this file's folder, else to the working directory.
base: fig8_auto
description: "Fig. 8 walk, 14 s: load x rolling coefficient x seed, and four more"

# Simulated time of every run [s] (shorthand for overrides: {duration: ...}).
duration: 14.0

# Applied to every run, before the grid point or the explicit run.
overrides:
  load.time: 6.15               # [s] the load, after the 4-step baseline (5.4 s)

# The cartesian product (the last axis varies fastest): 2 x 2 x 2 = 8 runs.
grid:
  load.mass_kg: [2.0, 5.0]                  # [kg]
  floor.rolling_coefficient: [0.05, 0.09]   # [-] the floor; the robot keeps its robot.mu
  random_seed: [1, 2]

# Explicit runs, after the grid's: each a mapping of dotted paths to values
# (a path to a sub-config takes a mapping, merged into the base's).
runs:
  - {load.mass_kg: 8.0}
  - {load.mass_kg: 5.0, floor.kind: carpet}
  - {load.mass_kg: 5.0, floor.kind: slope, floor.slope_deg: 2.0}   # [deg]
  - {load.mass_kg: 5.0, walk.step_length: 0.02}                    # [m]

record: false   # multibody: keep each run's Meshcat recording.html (large)
plots: true     # each run's PNG plots (about 1 s per run)
retries: 2      # how many worker-process deaths a run survives
