"""The load-estimation studies at full size: mass-accuracy, identify-mu and slope.

Each study's own scenario (``diagrams/study_*.yaml``: the default robot-side
configuration) as ``cartpush-drake study NAME`` runs it. Prints one JSON object
with each study's output under its name.

    python benchmarks/bench_studies.py [--out FILE]
"""

import argparse
import sys
from pathlib import Path

from _common import emit


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    from cartpush_drake.studies import identify_mu, mass_accuracy, slope

    out = {name: study.run()[0] for name, study in (
        ("mass_accuracy", mass_accuracy), ("identify_mu", identify_mu), ("slope", slope))}
    return emit(out, a.out, indent=1, default=float)


if __name__ == "__main__":
    main(sys.argv[1:])
