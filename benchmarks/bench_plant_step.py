"""The plant step: the largest discrete step that changes no result.

Runs ``fig5_load_added``, ``fig8_experiment`` and ``fig8_8kg`` (their full
durations, recording off, two runs at a time) at each plant step of
``--steps`` (default 1, 2, 3, 4, 5 ms; ``multibody.plant.time_step``) and compares
every public figure of each run with the 1 ms run of the same scenario:

* the ZMP offsets and the hand height (``*_m``) within 0.5 mm;
* the mass estimate, the true push, the trigger and return times within 5 %;
* nothing falls.

A step passes when all three scenarios pass. Prints one JSON object: per
step and scenario the figures, the largest deviation of each kind, whether
it passed, and the real-time factor; ``largest_passing_step_s``.

    python benchmarks/bench_plant_step.py [--steps 0.001,0.002,...] [--out FILE]
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from _common import emit

SCENARIOS = ("fig5_load_added", "fig8_experiment", "fig8_8kg")
#: Figures compared within an absolute tolerance [m].
LENGTHS = ("zmp_offset_x_before_m", "zmp_offset_x_loaded_m", "zmp_offset_x_final_m",
           "zmp_offset_y_before_m", "zmp_offset_y_final_m", "hand_height_m")
#: Figures compared within a relative tolerance.
RELATIVE = ("mass_estimate_kg", "force_true_x_N", "trigger_time_s", "zmp_return_time_s")
ABS_TOL_M = 0.0005
REL_TOL = 0.05


def run_one(case: tuple[str, float]) -> dict:
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import simulate

    name, step = case
    s = load_scenario(name)
    s.multibody.plant.time_step = step
    s.validate()
    m = simulate(s).metrics
    keep = {k: m.get(k) for k in (*LENGTHS, *RELATIVE)}
    return {"scenario": name, "time_step_s": step, "fell": bool(m["fell"]),
            "realtime_factor": m["realtime_factor"], **keep}


def compare(run: dict, ref: dict) -> dict:
    """The deviations of ``run`` from ``ref`` and whether they pass."""
    worst = {"mm": 0.0, "rel": 0.0}
    failures = []
    checks = [(k, "mm", lambda a, b: 1e3 * abs(a - b), 1e3 * ABS_TOL_M, "mm") for k in LENGTHS]
    checks += [(k, "rel", lambda a, b: abs(a - b) / max(abs(b), 1e-9), REL_TOL, "")
               for k in RELATIVE]
    for key, kind, dev, tol, unit in checks:
        a, b = run.get(key), ref.get(key)
        if a is None or b is None:
            if (a is None) != (b is None):
                failures.append(f"{key}: {a} vs {b}")
            continue
        d = dev(a, b)
        worst[kind] = max(worst[kind], d)
        if d > tol:
            failures.append(f"{key}: {d:.2f} mm" if unit else f"{key}: {100 * d:.1f} %")
    if run["fell"]:
        failures.append("fell")
    return {"worst_length_dev_mm": worst["mm"], "worst_rel_dev": worst["rel"],
            "passed": not failures, "failures": failures}


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", default="0.001,0.002,0.003,0.004,0.005",
                   help="plant steps [s], comma-separated; the first is the reference")
    p.add_argument("--scenarios", default=",".join(SCENARIOS))
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    steps = [float(x) for x in a.steps.split(",")]
    names = a.scenarios.split(",")
    cases = [(n, h) for h in steps for n in names]
    with ProcessPoolExecutor(max_workers=a.workers) as ex:
        runs = list(ex.map(run_one, cases))
    ref = {r["scenario"]: r for r in runs if r["time_step_s"] == steps[0]}
    table, passing = [], []
    for h in steps:
        rows = [r for r in runs if r["time_step_s"] == h]
        for r in rows:
            r.update(compare(r, ref[r["scenario"]]))
        ok = all(r["passed"] for r in rows)
        table.append({"time_step_s": h, "passed": ok, "runs": rows})
        if ok:
            passing.append(h)
    largest = None
    for h in steps:  # the largest step such that it and every smaller one pass
        if h not in passing:
            break
        largest = h
    res = {"reference_step_s": steps[0], "abs_tol_m": ABS_TOL_M, "rel_tol": REL_TOL,
           "steps": table, "largest_passing_step_s": largest}
    return emit(res, a.out, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
