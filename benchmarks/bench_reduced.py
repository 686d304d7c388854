"""Benchmark: wall time of the reduced-model study (medians over repeats).

Reports, as JSON, the median wall time and real-time factor of the Fig. 4
scenario and of the observer loop, and the ratio of the gain look-up modes
(recompute / nearest) — ratios, because single timings on a shared 2-core
machine swing by ±30 %.

    python benchmarks/bench_reduced.py [--repeats 5] [--out FILE]
"""

import argparse
import statistics
import time
from pathlib import Path

from _common import emit

from cartpush_drake.scenario import load_scenario
from cartpush_drake.simulation import simulate


def _time(scenario_file: str, repeats: int, **scheduler) -> dict:
    walls = []
    for _ in range(repeats):
        s = load_scenario(scenario_file)
        for k, v in scheduler.items():
            setattr(s.scheduler, k, v)
        t0 = time.perf_counter()
        r = simulate(s)
        walls.append(time.perf_counter() - t0)
    wall = statistics.median(walls)
    return {
        "scenario": scenario_file,
        "sim_time_s": r.metrics["sim_time_s"],
        "median_wall_s": wall,
        "median_realtime_factor": r.metrics["sim_time_s"] / wall,
        "simulate_only_realtime_factor": r.metrics["realtime_factor"],
        "walls_s": walls,
    }


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    fig4 = _time("fig4_model_validation.yaml", a.repeats)
    nearest = _time("reduced_observer_auto.yaml", a.repeats, mode="nearest")
    recompute = _time("reduced_observer_auto.yaml", a.repeats, mode="recompute")
    result = {
        "fig4": fig4,
        "observer_nearest": nearest,
        "observer_recompute": recompute,
        "ratio_recompute_over_nearest": recompute["median_wall_s"] / nearest["median_wall_s"],
    }
    return emit(result, a.out)


if __name__ == "__main__":
    main()
