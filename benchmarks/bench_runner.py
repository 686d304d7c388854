"""The multibody closed loop's real-time factor, this tree against a baseline commit.

Runs the same scenario (recording off) alternately with the package of this
tree and with the package of ``--baseline`` (checked out into a temporary git
worktree), one run at a time, ``--repeats`` times each, and reports the
medians, their ratio (this tree / baseline) and the median of the paired
ratios (run k of this tree over run k of the baseline, which cancels the
machine's slow drifts). The default baseline is the
last commit before the runner moved from a Python tick loop to Drake's
loggers and events.

    python benchmarks/bench_runner.py [--baseline REV] [--scenario NAME]
                                      [--duration S] [--repeats N] [--out FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from _common import emit

REPO = Path(__file__).resolve().parent.parent
#: The last commit with the hand-written tick loop.
BASELINE = "ffb05f2"


def _run(tree: Path, scenario: str, duration: float, out: Path) -> float:
    env = dict(os.environ, PYTHONPATH=str(tree))
    path = tree / "diagrams" / f"{scenario}.yaml"
    cmd = [sys.executable, "-m", "cartpush_drake.cli", "simulate", str(path), "--out",
           str(out), "--no-recording", "--duration", str(duration)]
    subprocess.run(cmd, check=True, env=env, cwd=tempfile.gettempdir(),
                   capture_output=True, text=True)
    return json.loads((out / "metrics.json").read_text())["realtime_factor"]


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--baseline", default=BASELINE)
    p.add_argument("--scenario", default="fig8_experiment")
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        wt = Path(tmp) / "baseline"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(wt),
                        a.baseline], check=True, capture_output=True)
        try:
            rtf = {"baseline": [], "this_tree": []}
            for k in range(a.repeats):
                for name, tree in (("baseline", wt), ("this_tree", REPO)):
                    rtf[name].append(_run(tree, a.scenario, a.duration,
                                          Path(tmp) / f"{name}_{k}"))
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force",
                            str(wt)], capture_output=True)
    med = {k: statistics.median(v) for k, v in rtf.items()}
    paired = [a / b for a, b in zip(rtf["this_tree"], rtf["baseline"], strict=True)]
    return emit({"scenario": a.scenario, "duration_s": a.duration,
                 "baseline_commit": a.baseline, "realtime_factors": rtf,
                 "median_baseline": med["baseline"], "median_this_tree": med["this_tree"],
                 "this_tree_over_baseline": med["this_tree"] / med["baseline"],
                 "paired_ratio_median": statistics.median(paired)}, a.out)


if __name__ == "__main__":
    main(sys.argv[1:])
