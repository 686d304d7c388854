"""Sweep throughput on Dask: the same sweep with 1 and with 2 local worker processes.

An 8-run multibody sweep (``fig8_experiment`` cut to 6 s, 8 random seeds,
recording and plots off) runs into a fresh output folder per setting on a
``LocalCluster`` of N single-threaded worker processes (``sweep_client``).
Reported per setting, as JSON: the cluster's start-up time, the sweep's wall
time (from the first submission to the table written, the workers' first
imports included) and runs per hour; then the ratio of the runs per hour of the
largest setting over the smallest (ideal: the ratio of the worker counts, on
as many free cores).

    python benchmarks/bench_sweep.py [--quick] [--runs N] [--duration S]
                                     [--scenario NAME] [--workers 1,2] [--out FILE]

``--quick``: 2 runs of 0.5 s (a check that it works, not a measurement).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from _common import emit


def _measure(items, workers: int) -> dict:
    from cartpush_drake.sweep import run_scenarios, sweep_client

    t0 = time.perf_counter()
    with sweep_client(workers=workers) as client, \
            tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        t1 = time.perf_counter()
        res = run_scenarios(items, Path(tmp) / "out", client=client, progress=False,
                            plots=False)
        t2 = time.perf_counter()
    wall = t2 - t1
    return {"workers": workers, "startup_s": t1 - t0, "sweep_wall_s": wall,
            "runs": len(items), "ok": res.count("ok"), "fell": res.count("fell"),
            "error": res.count("error"), "runs_per_hour": 3600.0 * len(items) / wall}


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="2 runs of 0.5 s")
    p.add_argument("--runs", type=int, default=8, help="runs (random seeds 1..N)")
    p.add_argument("--duration", type=float, default=6.0, help="simulated time per run [s]")
    p.add_argument("--scenario", default="fig8_experiment")
    p.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    if a.quick:
        a.runs, a.duration = 2, 0.5

    from cartpush_drake.sweep import parse_sweep

    seeds = ", ".join(str(k) for k in range(1, a.runs + 1))
    sweep = parse_sweep(f"base: {a.scenario}\nduration: {a.duration}\n"
                        f"grid: {{random_seed: [{seeds}]}}\n", source="bench_sweep")
    items = sweep.scenarios()
    settings = [_measure(items, int(n)) for n in a.workers.split(",")]
    lo, hi = settings[0], settings[-1]
    res = {"scenario": a.scenario, "duration_s": a.duration, "runs": a.runs,
           "quick": a.quick, "settings": settings,
           f"runs_per_hour_ratio_{hi['workers']}_over_{lo['workers']}":
               hi["runs_per_hour"] / lo["runs_per_hour"],
           # the keys of benchmarks/results.json
           "sweep_runs_per_hour_per_worker": hi["runs_per_hour"] / hi["workers"]}
    for s in settings:
        n = s["workers"]
        res[f"sweep_runs_per_hour_{n}_worker{'s' if n > 1 else ''}"] = s["runs_per_hour"]
    if lo["workers"] == 1 and hi["workers"] == 2:
        res["sweep_2_over_1_workers"] = hi["runs_per_hour"] / lo["runs_per_hour"]
    return emit(res, a.out)


if __name__ == "__main__":
    main(sys.argv[1:])
