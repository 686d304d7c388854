"""The multibody scenario files end to end, with the load-shift and walk figures.

Runs each scenario of ``diagrams/`` through :func:`cartpush_drake.simulation.simulate`
(two at a time on the 2-core machine, so the realtime factors are those of two
parallel runs; recording off) and reports, as JSON: the public metrics plus

* ``shift_x_m`` = zmp_offset_x_loaded − zmp_offset_x_before (the load's effect
  before the trigger), its ratio to ``predicted_zmp_offset_x_hand_m`` and to
  the Z_c prediction, and ``shift_y_m``;
* ``final_minus_before_x_m`` and ``zmp_return_time_s`` (first whole step after
  the trigger from which the mean local ZMP x stays within 3 mm of its
  no-load value for 4 steps, measured from the trigger);
* ``mass_error_rel``; the walk: distance, max torso tilt, max slip per stance.

    python benchmarks/bench_scenarios.py [NAME ...] [--out FILE]
"""

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from _common import emit

DEFAULT = ["walk_empty_cart", "fig5_load_added", "fig8_experiment", "fig8_experiment_ideal",
           "fig8_auto", "fig8_hands_low", "fig8_hands_low_zc", "fig8_8kg", "fall_shove"]


def run_one(name: str) -> dict:
    from cartpush_drake.evaluation.metrics import walk_summary
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import simulate

    r = simulate(load_scenario(name))
    m = dict(r.metrics)
    out = {"metrics": m}
    if m.get("zmp_offset_x_loaded_m") is not None and m.get("zmp_offset_x_before_m") is not None:
        shift = m["zmp_offset_x_loaded_m"] - m["zmp_offset_x_before_m"]
        out["shift_x_m"] = shift
        out["shift_y_m"] = m["zmp_offset_y_loaded_m"] - m["zmp_offset_y_before_m"]
        if m["mass_true_kg"] > 0:
            out["shift_ratio_hand"] = shift / m["predicted_zmp_offset_x_hand_m"]
            out["shift_ratio_zc"] = shift / m["predicted_zmp_offset_x_m"]
    if m.get("zmp_offset_x_final_m") is not None and m.get("zmp_offset_x_before_m") is not None:
        out["final_minus_before_x_m"] = m["zmp_offset_x_final_m"] - m["zmp_offset_x_before_m"]
    out["zmp_return_time_s"] = m.get("zmp_return_time_s")
    if m["mass_true_kg"] > 0:
        out["mass_error_rel"] = m["mass_estimate_kg"] / m["mass_true_kg"] - 1.0
    w = walk_summary(r)
    for k in ("walked_m", "torso_tilt_max_deg", "slip_max_per_stance_m"):
        out[k] = w[k]
    return {name: out}


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("names", nargs="*", default=DEFAULT)
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    with ProcessPoolExecutor(max_workers=2) as pool:
        results = {}
        for r in pool.map(run_one, a.names):
            results.update(r)
    return emit(results, a.out, indent=1, default=float)


if __name__ == "__main__":
    main(sys.argv[1:])
