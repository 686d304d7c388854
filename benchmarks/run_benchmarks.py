"""Run every benchmark and write its JSON into --out (``make bench``)."""

import argparse
import importlib.util
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--out", type=Path, default=Path("outputs/benchmarks"))
    p.add_argument("--only", default=None, help="run only bench_<ONLY>.py")
    a = p.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    for f in sorted(HERE.glob("bench_*.py")):
        name = f.stem[len("bench_"):]
        if a.only and name != a.only:
            continue
        print(f"== {f.name}", flush=True)
        spec = importlib.util.spec_from_file_location(f.stem, f)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        mod.main(["--out", str(a.out / f"{name}.json")])
    return 0


if __name__ == "__main__":
    sys.exit(main())
