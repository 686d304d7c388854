"""The change detector's pair test and provisional steps, on and off, tuning seeds.

Each case is a run of ``diagrams/study_robustness.yaml`` as the study makes
it (:func:`cartpush_drake.studies.robustness.study_scenario`: realistic
sensors, the realistic plant on one of the study's unknown floors, the
robot's mu that floor's refined identification, the estimated mass), on the
tuning seeds 1100–1109 (floor = seed mod 10): 2 kg at a step boundary
(7.65 s: the whole first loaded step, where a light load is hardest to tell
from a scatter that the start-up inflated) and 5 kg at the seed's phase of
the gait cycle.
Each runs with the default detector (``estimator.change_pair_sigma_factor``
2.5, ``provisional_steps`` 2, ``blend_step_provisional``) and with the three
off (0, 1, False: the detector before them). The settings were chosen on
these runs, so none is a held-out figure.
Reports per run the final estimate, the first published one, the detection
time, the return time (the true CoP back within 3 mm) and the false
triggers; the summary counts missed loads (no estimate), the median and
largest final-estimate error and the false triggers per setting.

    python benchmarks/bench_pair_test.py [--out FILE]
"""

import statistics
import sys

from _common import runs_main

#: The floors' refined mu of the robustness study's identification (commit 02b11a4).
MU = (0.0659, 0.0890, 0.0637, 0.0852, 0.0858, 0.0613, 0.0988, 0.0582, 0.0830, 0.1011)
#: (load [kg], load time [s], None: the seed's phase)
LOADS = ((2.0, 7.65), (5.0, None))
SEEDS = range(1100, 1110)
#: the two settings: (change_pair_sigma_factor, provisional_steps, blend_step_provisional)
SETTINGS = {"on": (2.5, 2, True), "off": (0.0, 1, False)}


def run_one(job: tuple) -> dict:
    from cartpush_drake.simulation import simulate
    from cartpush_drake.studies import robustness as R

    (load, t_load), seed, setting = job
    floor = seed % 10
    run = R.seed_run(load, seed, floor, MU[floor])
    if t_load is not None:
        run.load_time = t_load
    s = R.study_scenario(run)
    e = s.estimator
    e.change_pair_sigma_factor, e.provisional_steps, e.blend_step_provisional = SETTINGS[setting]
    m = simulate(s).metrics
    ev = (m.get("events") or [{}])[0]
    est = ev.get("estimate_kg")
    return {"load_kg": load, "seed": seed, "floor": floor, "setting": setting,
            "load_time_s": s.load.time, "at_boundary": t_load is not None,
            "fell": bool(m["fell"]), "estimate_kg": est,
            "mass_error_rel": None if not est else est / load - 1.0,
            "first_estimate_kg": ev.get("first_estimate_kg"),
            "detection_time_s": ev.get("detection_time_s"),
            "return_time_s": ev.get("return_time_s"),
            "false_triggers": int(m.get("false_triggers") or 0)}


def summary(runs: list[dict]) -> dict:
    out = {}
    for setting in SETTINGS:
        rs = [r for r in runs if r["setting"] == setting]
        errs = [abs(r["mass_error_rel"]) if r["mass_error_rel"] is not None else float("inf")
                for r in rs]
        out[setting] = {
            "runs": len(rs), "missed": sum(not r["estimate_kg"] for r in rs),
            "falls": sum(r["fell"] for r in rs),
            "mass_error_rel_median": statistics.median(errs) if errs else None,
            "mass_error_rel_worst": "inf" if max(errs, default=0) == float("inf")
            else max(errs, default=None),
            "false_triggers": sum(r["false_triggers"] for r in rs),
            "never_returned": sum(r["return_time_s"] is None for r in rs)}
    return out


def main(argv=None) -> dict:
    jobs = [(lt, seed, setting) for lt in LOADS for seed in SEEDS for setting in SETTINGS]
    return runs_main(argv, __doc__.splitlines()[0], jobs, run_one, summary)


if __name__ == "__main__":
    main(sys.argv[1:])
