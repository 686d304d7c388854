"""The held-out robustness study at full size: `study robustness` with 40 seeds per load.

``diagrams/study_robustness.yaml`` (the default robot-side configuration on
the realistic plant: every ``plant:`` term on, realistic sensors, the
estimated mass) at 2, 5 and 8 kg on reporting seeds 5000–5039, 5100–5139,
5200–5239, the load at any phase of a gait cycle, each run on one of ten
unknown floors with the robot's mu from that floor's identification (20
known-load runs on tuning seeds), two runs at a time. Prints the study's JSON
(per load the failures by cause with their seeds, the medians and 90th
percentiles with failures as "inf", every run; per floor the true C_rr and
the mu identified).

    python benchmarks/bench_robustness.py [--seeds N] [--loads KG ...]
        [--identify-uncompensated] [--no-calibrate-mass] [--out FILE]
"""

import sys

from _common import emit, held_out_parser


def main(argv=None) -> dict:
    p = held_out_parser(__doc__.splitlines()[0], "seeds", 40, "reporting seeds per load")
    p.add_argument("--loads", type=float, nargs="+", default=None,
                   help="the loads [kg] (default: the study's 2, 5 and 8 kg)")
    p.add_argument("--no-calibrate-mass", dest="calibrate_mass", action="store_false",
                   help="the robot's estimates are not mapped through its floor's "
                        "identification (estimator.mass_calibration empty)")
    a = p.parse_args(argv)
    from cartpush_drake.studies import robustness

    out, _ = robustness.run(seeds=a.seeds, loads=a.loads,
                            identify_compensated=a.identify_compensated,
                            calibrate_mass=a.calibrate_mass)
    return emit(out, a.out, indent=1, default=float)


if __name__ == "__main__":
    main(sys.argv[1:])
