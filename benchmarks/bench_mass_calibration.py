"""The robot's two-point mass calibration, off and on, tuning seeds.

Each case is a run of ``diagrams/study_robustness.yaml`` as the study makes
it (:func:`cartpush_drake.studies.robustness.study_scenario`: realistic
sensors, the realistic plant on one of the study's unknown floors, the
estimated mass, the robot's mu the floor's refined identification), on the
tuning seeds 1100–1109 (floor = seed mod 10), 2 and 5 kg at the seed's phase
of the gait cycle, with ``estimator.mass_calibration`` empty (off: mu alone)
and the floor's pairs (on: the refinement runs' estimates of the known 2 and
4 kg loads scaled to the refined mu, ``floors.refined_floor``). The
calibrations and mu are those of the robustness study's identification at
commit 2a1e80e (tuning seeds 3000 and up; the code path of its runs is that
of today's identification). Nothing reported here is a held-out figure.
Reports per run and per setting and load what ``bench_fsr_saturation.py``
reports.

    python benchmarks/bench_mass_calibration.py [--out FILE]
"""

import sys

from _common import runs_main
from bench_fsr_saturation import record
from bench_fsr_saturation import summary as _summary

#: The floors' refined mu (the robustness study's identification, commit 2a1e80e).
MU = (0.06558859312866726, 0.08868871148953443, 0.06513331328778728,
      0.0863419459517242, 0.08477158849227462, 0.06422683964836817,
      0.09746961018197875, 0.059717752665659755, 0.08405296141321737,
      0.10245298567341835)
#: Their calibrations: ``(estimate, load)`` [kg] of the 2 and 4 kg refinement runs.
CALIBRATION = (
    ((1.8643329305372154, 2.0), (4.067833534731392, 4.0)),
    ((1.9211927854085353, 2.0), (4.039403607295733, 4.0)),
    ((1.7883314916506525, 2.0), (4.105834254174673, 4.0)),
    ((2.186239947903571, 2.0), (3.9068800260482153, 4.0)),
    ((1.9347508268225333, 2.0), (4.032624586588733, 4.0)),
    ((2.034521044046216, 2.0), (3.982739477976892, 4.0)),
    ((1.8917767529562297, 2.0), (4.054111623521885, 4.0)),
    ((2.010690288608422, 2.0), (3.9946548556957895, 4.0)),
    ((1.887205740449963, 2.0), (4.056397129775018, 4.0)),
    ((2.03280729976401, 2.0), (3.983596350117995, 4.0)),
)
SETTINGS = ("off", "on")
LOADS = (2.0, 5.0)
SEEDS = range(1100, 1110)


def run_one(job: tuple) -> dict:
    from cartpush_drake.simulation import simulate
    from cartpush_drake.studies import robustness as R

    load, seed, setting = job
    floor = seed % 10
    run = R.seed_run(load, seed, floor, MU[floor])
    if setting == "on":
        run.mass_calibration = [list(p) for p in CALIBRATION[floor]]
    s = R.study_scenario(run)
    return record(load, seed, floor, setting, s, simulate(s).metrics)


def summary(runs: list[dict]) -> dict:
    return _summary(runs, SETTINGS)


def main(argv=None) -> dict:
    jobs = [(load, seed, setting) for load in LOADS for seed in SEEDS for setting in SETTINGS]
    return runs_main(argv, __doc__.splitlines()[0], jobs, run_one, summary)


if __name__ == "__main__":
    main(sys.argv[1:])
