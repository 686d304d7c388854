"""The held-out events study at full size: ``cartpush-drake study events`` with 40 runs.

The kinds of ``diagrams/events/`` (load put on, removed, two loads, ramped,
dropped box, mid-step, carpet, loaded start with a calibration walked on a
tuning seed) with random times, phases and masses on reporting seeds
6000–6039, on the realistic plant and ten unknown floors, the robot's mu from
each floor's identification (tuning seeds), two runs at a time. Prints the
study's JSON (per event the return time, the first published estimate, when
and its error; per run the false triggers and falls; the summary overall and
per kind, with never-returns and missing estimates as "inf").

    python benchmarks/bench_events_study.py [--runs N] [--files-plant] [--identify-uncompensated]
        [--out FILE]

``--files-plant`` runs the scenario files' own plant (the controller's model)
and mu instead of the realistic plant and the unknown floors.
"""

import sys

from _common import emit, held_out_parser


def main(argv=None) -> dict:
    p = held_out_parser(__doc__.splitlines()[0], "runs", 40, "runs of the events kinds")
    p.add_argument("--files-plant", action="store_true",
                   help="the scenario files' plant and mu (no realism, no unknown floor)")
    p.add_argument("--no-calibrate-mass", dest="calibrate_mass", action="store_false",
                   help="the robot's estimates are not mapped through its floor's "
                        "identification (estimator.mass_calibration empty)")
    a = p.parse_args(argv)
    from cartpush_drake.studies import events

    out, _ = events.run(seeds=a.runs, realistic=not a.files_plant,
                         identify_compensated=a.identify_compensated,
                         calibrate_mass=a.calibrate_mass)
    return emit(out, a.out, indent=1, default=float)


if __name__ == "__main__":
    main(sys.argv[1:])
