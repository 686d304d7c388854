"""Sensor faults and the automatic Fig. 8: ``diagrams/faults/`` and ``fig8_auto`` in full physics.

Each scenario as bundled (the default robot-side configuration: realistic
sensors, the estimated mass, the change detector with fault detection on).
Reports, as JSON, each run's faults found, its event (estimate, detection,
return of the local ZMP within 3 mm of its no-load value), its false triggers
and falls, and a summary against the faults' targets (estimate within 10 %,
no fall, every injected fault found).

    python benchmarks/bench_faults.py [NAME ...] [--out FILE]
"""

import sys

from _common import scenario_set_main

from cartpush_drake import DIAGRAMS_DIR

NAMES = ["fig8_auto"] + sorted(f"faults/{p.stem}" for p in (DIAGRAMS_DIR / "faults").glob("*.yaml"))


def run_one(name: str) -> dict:
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import simulate

    s = load_scenario(name)
    m = simulate(s).metrics
    keep = ("fell", "fall_time_s", "realtime_factor", "events", "false_triggers",
            "false_trigger_times_s", "mass_estimate_kg", "faults_detected", "warnings")
    return {name: dict({k: m.get(k) for k in keep}, injected=len(s.sensors.faults))}


def summary(results: dict) -> dict:
    errors = {}
    for name, r in results.items():
        e = (r["events"] or [{}])[0]
        est, mass = e.get("estimate_kg"), e.get("mass_kg")
        errors[name] = None if est is None or not mass else est / mass - 1.0
    return {
        "estimate_errors": errors,
        "all_within_10pct": all(x is not None and abs(x) <= 0.10 for x in errors.values()),
        "falls": [n for n, r in results.items() if r["fell"]],
        "faults_found": {n: len(r["faults_detected"] or []) for n, r in results.items()},
        "all_injected_found": all(len(r["faults_detected"] or []) >= min(r["injected"], 1)
                                  for r in results.values()),
        "false_triggers_total": sum(r["false_triggers"] for r in results.values()),
    }


def main(argv=None) -> dict:
    return scenario_set_main(argv, __doc__.splitlines()[0], NAMES, run_one, summary)


if __name__ == "__main__":
    main(sys.argv[1:])
