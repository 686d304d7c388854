"""Loads that come and go: every scenario of ``diagrams/events/`` in full physics.

Realistic sensors, the estimated mass, the change detector and the scheduler
re-triggered on each change (the scenarios' settings). Runs two at a time and
reports, as JSON, each scenario's ``events`` metrics, its false triggers and
falls, and the summary the done-when of the events work asks for: the median
and the largest time from an event until the local ZMP is back within 3 mm of
its no-load value, the largest estimate error per event (relative, or absolute
for a removal), the triggers per event and the triggers of the empty walk.

    python benchmarks/bench_events.py [NAME ...] [--out FILE]
"""

import statistics
import sys

from _common import scenario_set_main

from cartpush_drake import DIAGRAMS_DIR

NAMES = sorted(p.stem for p in (DIAGRAMS_DIR / "events").glob("*.yaml"))


def run_one(name: str) -> dict:
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import simulate

    r = simulate(load_scenario(f"events/{name}"))
    m = r.metrics
    keep = ("fell", "fall_time_s", "realtime_factor", "events", "false_triggers",
            "false_trigger_times_s", "no_load_zmp_offset_x_m", "estimate_valid", "warnings")
    return {name: {k: m[k] for k in keep}}


def estimate_error(e: dict) -> float | None:
    """Relative error of an event's estimate, or the absolute error [kg] of a
    removal (the load back to 0)."""
    if e["estimate_kg"] is None:
        return None
    if e["mass_kg"] == 0:
        return abs(e["estimate_kg"])
    return abs(e["estimate_kg"] / e["mass_kg"] - 1.0)


def summary(results: dict) -> dict:
    events = [(n, e) for n, r in results.items() for e in r["events"]]
    returns = [e["return_time_s"] for _, e in events]
    finite = [x for x in returns if x is not None]
    errors = {f"{n}@{e['time_s']:g}s": estimate_error(e) for n, e in events}
    within = [(e["estimate_kg"] is not None
               and abs(e["estimate_kg"] - e["mass_kg"]) <= max(0.08 * e["mass_kg"], 0.25))
              for _, e in events]
    return {
        "n_events": len(events),
        "return_time_s_median": statistics.median(finite) if finite else None,
        "return_time_s_max": max(finite) if len(finite) == len(returns) else None,
        "returns_never": [f"{n}@{e['time_s']:g}s" for n, e in events
                          if e["return_time_s"] is None],
        "estimate_errors": errors,
        "all_estimates_within_8pct_or_0.25kg": all(within),
        "detected_all": all(e["detection_time_s"] is not None for _, e in events),
        "false_triggers_total": sum(r["false_triggers"] for r in results.values()),
        "empty_walk_triggers": results.get("empty_60s", {}).get("false_triggers"),
        "falls": [n for n, r in results.items() if r["fell"]],
    }


def main(argv=None) -> dict:
    return scenario_set_main(argv, __doc__.splitlines()[0], NAMES, run_one, summary)


if __name__ == "__main__":
    main(sys.argv[1:])
