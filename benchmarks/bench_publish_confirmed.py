"""The change detector's ``publish_confirmed`` on and off, on the events set.

Every scenario of ``diagrams/events/`` (realistic sensors, the estimated
mass, the default robot side, the controller's own plant) twice: as it is
(the default: a change is published by the step that holds it) and with
``estimator.publish_confirmed`` (a change published by the step after it).
Reports per event the return time (the true CoP back within 3 mm), the first
published estimate, its time and error, and per scenario falls and false
triggers; the summary counts the first estimates within 20 % and the return
median for each setting.

    python benchmarks/bench_publish_confirmed.py [--out FILE]
"""

import statistics
import sys

from _common import runs_main
from bench_events import NAMES


def run_one(name_flag: tuple) -> dict:
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import simulate

    name, flag = name_flag
    s = load_scenario(f"events/{name}")
    s.estimator.publish_confirmed = flag
    m = simulate(s).metrics
    events = []
    for e in m["events"]:
        first = e["first_estimate_kg"]
        ref = e["mass_kg"] if e["mass_kg"] > 0 else None
        events.append({"time_s": e["time_s"], "mass_kg": e["mass_kg"],
                       "return_time_s": e["return_time_s"], "first_estimate_kg": first,
                       "first_estimate_time_s": e["first_estimate_time_s"],
                       "estimate_kg": e["estimate_kg"]})
        if first is not None and ref is not None:
            events[-1]["first_estimate_error_rel"] = first / ref - 1.0
    return {"name": name, "publish_confirmed": flag, "fell": bool(m["fell"]),
            "fall_time_s": m.get("fall_time_s"), "false_triggers": m["false_triggers"],
            "events": events}


def first_within(e: dict, previous: float) -> bool | None:
    """Whether an event's first published estimate is within 20 % of the load
    change (a removal: of the load removed, ``previous`` [kg]); None without
    a load change."""
    change = abs(e["mass_kg"] - previous)
    if change == 0:
        return None
    if e["first_estimate_kg"] is None:
        return False
    return abs(e["first_estimate_kg"] - e["mass_kg"]) <= 0.2 * change


def summary(runs: list[dict]) -> dict:
    out = {}
    for flag in (False, True):
        rs = [r for r in runs if r["publish_confirmed"] == flag]
        within, returns = [], []
        for r in rs:
            prev = 0.0
            for e in r["events"]:
                w = first_within(e, prev)
                if w is not None:
                    within.append(w)
                returns.append(e["return_time_s"])
                prev = e["mass_kg"]
        median = (statistics.median([x if x is not None else float("inf") for x in returns])
                  if returns else None)
        out["on" if flag else "off"] = {
            "events": len(returns),
            "first_estimate_within_20pct": sum(within), "load_changes": len(within),
            "return_time_s_median": "inf" if median == float("inf") else median,
            "never_back": sum(x is None for x in returns),
            "falls": [r["name"] for r in rs if r["fell"]],
            "false_triggers": sum(r["false_triggers"] for r in rs)}
    return out


def main(argv=None) -> dict:
    cases = [(n, f) for n in NAMES for f in (False, True)]
    return runs_main(argv, __doc__.splitlines()[0], cases, run_one, summary)


if __name__ == "__main__":
    main(sys.argv[1:])
