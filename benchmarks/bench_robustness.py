"""The robustness study at full size: ``cartpush-drake study robustness`` with 20 seeds per load.

``diagrams/study_robustness.yaml`` (the default robot-side configuration on
the realistic plant: every ``plant:`` term on, realistic sensors, the
estimated mass) at 2, 5 and 8 kg, seeds 1000–1019, 1100–1119, 1200–1219, two
runs at a time. Prints the study's JSON (per load the medians, 90th
percentiles, worst values, falls, every run).

    python benchmarks/bench_robustness.py [--seeds N] [--out FILE]
"""

import argparse
import sys
from pathlib import Path

from _common import emit


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=20)
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    from cartpush_drake.studies import robustness

    out, _ = robustness.run(seeds=a.seeds)
    return emit(out, a.out, indent=1, default=float)


if __name__ == "__main__":
    main(sys.argv[1:])
