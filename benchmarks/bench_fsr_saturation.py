"""Saturated FSR readings completed from the weight balance, off and on, tuning seeds.

Each case is a run of ``diagrams/study_robustness.yaml`` as the study makes
it (:func:`cartpush_drake.studies.robustness.study_scenario`: realistic
sensors, the realistic plant with the FSRs' 25 N range on one of the study's
unknown floors, the estimated mass), on the tuning seeds 1100–1109 (floor =
seed mod 10), 2 and 5 kg at the seed's phase of the gait cycle, with
``sensors.fsr_saturation`` off (the default) and on. Each setting walks with
the robot's mu of its own identification: the robustness study's refined
fit (known loads on tuning seeds 3000 and up) made with the same setting,
since the completion changes how large the observer reads a push.
Nothing reported here is a held-out figure.
Reports per run the final estimate, the first published one, the return time
(the true CoP back within 3 mm), the false triggers and the robustness
study's failure causes; the summary, per setting and load, the median and
largest final-estimate error, the first estimates within 20 %, the return
median and the failures.

    python benchmarks/bench_fsr_saturation.py [--out FILE]
"""

import math
import statistics
import sys

from _common import runs_main

#: The floors' refined mu per setting: "off" from the robustness study at
#: commit 2a1e80e (before the completion existed; its code path is that of
#: "off"), "on" from the same identification runs with the completion on
#: (``robustness.identify_refined`` over ``robustness.plan_runs``' tuning
#: seeds, commit 00965c5 with ``sensors.fsr_saturation: true``).
MU = {"off": (0.06558859312866726, 0.08868871148953443, 0.06513331328778728,
              0.0863419459517242, 0.08477158849227462, 0.06422683964836817,
              0.09746961018197875, 0.059717752665659755, 0.08405296141321737,
              0.10245298567341835),
      "on": (0.07119366494669734, 0.09856028872714738, 0.08598148243907588,
             0.09168327270435561, 0.10062116343669912, 0.06821691532929514,
             0.1111233259218585, 0.0668085546090554, 0.09410987668610621,
             0.11066854685340873)}
LOADS = (2.0, 5.0)
SEEDS = range(1100, 1110)


def record(load: float, seed: int, floor: int, setting: str, s, m: dict) -> dict:
    """One case's figures (plain types) from its scenario ``s`` and metrics
    ``m``, with the robustness study's failure causes."""
    from cartpush_drake.studies import robustness as R

    ev = (m.get("events") or [{}])[0]
    est, first = ev.get("estimate_kg"), ev.get("first_estimate_kg")
    rec = {"load_kg": load, "seed": seed, "floor": floor, "setting": setting,
           "load_time_s": s.load.time, "fell": bool(m["fell"]), "success": m.get("success"),
           "estimate_kg": est, "mass_error_rel": None if not est else est / load - 1.0,
           "first_estimate_kg": first,
           "first_estimate_error_rel": None if not first else first / load - 1.0,
           "return_time_s": ev.get("return_time_s"),
           "false_triggers": int(m.get("false_triggers") or 0),
           "false_trigger_times_s": m.get("false_trigger_times_s", [])}
    rec["failure_causes"] = R.failure_causes(rec)
    return rec


def run_one(job: tuple) -> dict:
    from cartpush_drake.simulation import simulate
    from cartpush_drake.studies import robustness as R

    load, seed, setting = job
    floor = seed % 10
    s = R.study_scenario(R.seed_run(load, seed, floor, MU[setting][floor]))
    s.sensors.fsr_saturation = setting == "on"
    return record(load, seed, floor, setting, s, simulate(s).metrics)


def _inf(x) -> float:
    return math.inf if x is None else abs(float(x))


def summary(runs: list[dict], settings=tuple(MU)) -> dict:
    """Per setting and load (``"off_2kg"``, …, those with runs): the final
    estimates' median and worst error, the first estimates within 20 %, the
    return median (+inf for a run never back), the runs never back, with a
    false trigger, fallen, failed (any failure cause)."""
    out = {}
    for setting in settings:
        for load in LOADS:
            rs = [r for r in runs if r["setting"] == setting and r["load_kg"] == load]
            if not rs:
                continue
            errs = [_inf(r["mass_error_rel"]) for r in rs]
            ret = sorted(math.inf if r["return_time_s"] is None else r["return_time_s"]
                         for r in rs)
            out[f"{setting}_{load:g}kg"] = {
                "runs": len(rs),
                "mass_error_rel_median": statistics.median(errs) if errs else None,
                "mass_error_rel_worst": max(errs, default=None),
                "first_within_20pct": sum(_inf(r["first_estimate_error_rel"]) <= 0.2
                                          for r in rs),
                "return_median_s": statistics.median(ret) if ret else None,
                "never_returned": sum(r["return_time_s"] is None for r in rs),
                "false_trigger_runs": sum(r["false_triggers"] > 0 for r in rs),
                "falls": sum(r["fell"] for r in rs),
                "failures": sum(bool(r["failure_causes"]) for r in rs)}
    return {k: {kk: ("inf" if vv == math.inf else vv) for kk, vv in v.items()}
            for k, v in out.items()}


def main(argv=None) -> dict:
    jobs = [(load, seed, setting) for load in LOADS for seed in SEEDS for setting in MU]
    return runs_main(argv, __doc__.splitlines()[0], jobs, run_one, summary)


if __name__ == "__main__":
    main(sys.argv[1:])
