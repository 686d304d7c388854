"""Sweeps: many runs of one scenario with overrides, on Dask distributed.

``cartpush-drake sweep SWEEP.yaml --out DIR [--workers N | --scheduler ADDR]``
runs every scenario of a sweep file, one :func:`~cartpush_drake.simulation.simulate`
per Dask task, and writes ``DIR/runs/<run_key>/`` per run, ``DIR/sweep.yaml``
(the sweep as resolved) and ``DIR/results.parquet`` (one row per run). A sweep
file (all keys optional but ``base``)::

    base: fig8_experiment      # bundled scenario name, or a YAML path
    duration: 10.0             # [s], every run (same as overrides: {duration: 10})
    overrides: {floor.kind: carpet}   # every run
    grid:                      # cartesian product, the last axis fastest
      load.mass_kg: [2.0, 5.0]
      random_seed: [1, 2]
    runs:                      # explicit runs, after the grid's
      - {load.mass_kg: 8.0, floor.slope_deg: 2.0}
    record: false              # multibody: each run's recording.html
    plots: true                # each run's PNG plots
    retries: 2                 # worker deaths a run survives
    allow_long: false          # > 600 s runs, > 10000 runs

Runs are keyed by the hash of their resolved scenario (:func:`run_key`); a run
whose ``metrics.json`` exists is not run again, so a sweep interrupted or run
twice continues where it stopped. Modules: :mod:`~cartpush_drake.sweep.spec`
(the file), :mod:`~cartpush_drake.sweep.engine` (Dask),
:mod:`~cartpush_drake.sweep.table` (the folders and the table's columns).

Python::

    from cartpush_drake.sweep import load_sweep, run_scenarios, run_sweep, sweep_client

    result = run_sweep(load_sweep("sweep.yaml"), "outputs/sweep", workers=2)
    with sweep_client(workers=2) as client:     # one cluster for many batches
        rows = run_scenarios(items, "outputs/map", client=client).rows
"""

from cartpush_drake.sweep.engine import (
    SweepInterrupted,
    SweepResult,
    check_sweep_dir,
    default_workers,
    run_scenarios,
    run_sweep,
    sweep_client,
)
from cartpush_drake.sweep.spec import (
    Sweep,
    SweepError,
    apply_overrides,
    load_sweep,
    override_paths,
    parse_sweep,
    run_key,
)
from cartpush_drake.sweep.table import read_table

__all__ = ["Sweep", "SweepError", "SweepInterrupted", "SweepResult", "apply_overrides",
           "check_sweep_dir", "default_workers", "load_sweep", "override_paths",
           "parse_sweep", "read_table", "run_key", "run_scenarios", "run_sweep",
           "sweep_client"]
