"""Run every benchmark script and keep its JSON in --out (``make bench``).

Each ``benchmarks/bench_*.py`` prints one JSON object on stdout; it is saved
as ``OUT/<name>.json``. Benchmarks are not tests: they report medians, ratios
and long-run figures.
"""

import argparse
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("outputs/benchmarks"))
    p.add_argument("--only", default=None, help="run only bench_<ONLY>.py")
    a = p.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    status = 0
    for f in sorted(HERE.glob("bench_*.py")):
        name = f.stem[len("bench_"):]
        if a.only and name != a.only:
            continue
        print(f"== {f.name}", flush=True)
        r = subprocess.run([sys.executable, str(f)], capture_output=True, text=True)
        if r.returncode != 0:
            print(r.stderr[-2000:], file=sys.stderr)
            status = 1
            continue
        (a.out / f"{name}.json").write_text(r.stdout)
        print(f"   -> {a.out / (name + '.json')}")
    return status


if __name__ == "__main__":
    sys.exit(main())
