"""The measured-ZMP trim on and off, on the robustness study's plant, tuning seeds.

Each case is a run of ``diagrams/study_robustness.yaml`` as the study makes
it (:func:`cartpush_drake.studies.robustness.study_scenario`: realistic
sensors, the realistic plant on one of the study's unknown floors, the
robot's mu from that floor's identification, the estimated mass, the load at
the seed's phase of the gait cycle), with ``trim.enabled`` on (the default)
and off. The seeds are tuning seeds (1000–1219, the old robustness range):
the trim's settings were chosen on these runs, so none of them is a held-out
figure. Reports per run the return time, the largest whole-step true-CoP
error against the no-load value over the six steps before the last (the
stop), the trims at the end, the final estimate, falls and false triggers.

    python benchmarks/bench_trim.py [--out FILE]
"""

import sys

from _common import runs_main

#: (load [kg], tuning seed, floor, that floor's identified mu (the robustness study))
CASES = ((2.0, 1002, 2, 0.0581), (5.0, 1102, 2, 0.0581), (5.0, 1103, 3, 0.0786),
         (5.0, 1106, 6, 0.0910), (5.0, 1108, 8, 0.0817), (8.0, 1202, 2, 0.0581))


def run_one(case_trim: tuple) -> dict:
    import numpy as np

    from cartpush_drake.simulation import simulate
    from cartpush_drake.studies import robustness as R

    (load, seed, floor, mu), trim = case_trim
    run = R.seed_run(load, seed, floor, mu)
    start, cycle = R.gait_cycle(R.load_scenario(R.SCENARIO))
    t, phase = run.load_time, (run.load_time - start) / cycle
    s = R.study_scenario(run)
    s.trim.enabled = trim
    res = simulate(s)
    m = res.metrics
    ev = (m.get("events") or [{}])[0]
    ts, d = res.series["t"], res.series["deviation"][0]
    b = res.plan.step_boundaries()
    means = np.array([float(np.mean(d[(ts >= a) & (ts < c)]))
                      for a, c in zip(b[:-1], b[1:], strict=True) if c <= ts[-1]])
    no_load = m.get("no_load_zmp_offset_x_m")
    # the last step ends the walk with the feet together: the six before it
    last = None if no_load is None else float(np.abs(means[-7:-1] - no_load).max())
    trims = res.series.get("zmp_trim")
    return {"load_kg": load, "seed": seed, "floor": floor, "mu_robot": mu, "trim": trim,
            "load_time_s": t, "load_phase": phase, "fell": bool(m["fell"]),
            "return_time_s": ev.get("return_time_s"),
            "last_six_steps_error_max_m": last,
            "trim_final_m": None if trims is None else [float(v) for v in trims[:, -1]],
            "mass_estimate_kg": m.get("mass_estimate_kg"),
            "false_triggers": int(m.get("false_triggers") or 0)}


def main(argv=None) -> dict:
    jobs = [(c, trim) for c in CASES for trim in (True, False)]
    return runs_main(argv, __doc__.splitlines()[0], jobs, run_one)


if __name__ == "__main__":
    main(sys.argv[1:])
