"""Shared by the benchmark scripts (not a benchmark itself)."""

import json
from pathlib import Path


def emit(result: dict, out: Path | None, **json_kwargs) -> dict:
    """Print ``result`` as JSON and, with ``out``, also write it there."""
    text = json.dumps(result, indent=json_kwargs.pop("indent", 2), **json_kwargs)
    print(text)
    if out:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text + "\n")
    return result


def held_out_parser(description: str, count: str, default: int, help_count: str):
    """The command line of a held-out study benchmark: ``--COUNT N``,
    ``--identify-uncompensated`` (``identify_compensated`` False) and ``--out FILE``."""
    import argparse

    p = argparse.ArgumentParser(description=description)
    p.add_argument(f"--{count}", type=int, default=default, help=help_count)
    p.add_argument("--identify-uncompensated", dest="identify_compensated",
                   action="store_false",
                   help="the floors' identification runs without compensation "
                        "(scheduler.trigger none; default: the known load compensated, "
                        "the conditions the identified mu is used in)")
    p.add_argument("--out", type=Path, default=None)
    return p


def scenario_set_main(argv, description: str, names: list[str], run_one, summary) -> dict:
    """The command line of a scenario-set benchmark: ``[NAME ...] [--out FILE]``;
    ``run_one(name) -> {name: figures}`` two at a time, then
    ``{"scenarios": ..., "summary": summary(scenarios)}`` emitted."""
    import argparse
    from concurrent.futures import ProcessPoolExecutor

    p = argparse.ArgumentParser(description=description)
    p.add_argument("names", nargs="*", default=names)
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    results: dict = {}
    with ProcessPoolExecutor(max_workers=2) as pool:
        for r in pool.map(run_one, a.names):
            results.update(r)
    return emit({"scenarios": results, "summary": summary(results)}, a.out, indent=1,
                default=float)


def runs_main(argv, description: str, jobs: list, run_one, summary=None) -> dict:
    """The command line of a benchmark of paired runs (a setting on and off):
    ``[--out FILE]``; ``run_one(job)`` for each of ``jobs``, two at a time,
    then ``{"runs": [...]}`` (and ``"summary": summary(runs)`` when given)
    emitted."""
    import argparse
    from concurrent.futures import ProcessPoolExecutor

    p = argparse.ArgumentParser(description=description)
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    with ProcessPoolExecutor(max_workers=2) as pool:
        runs = list(pool.map(run_one, jobs))
    out = {"runs": runs} if summary is None else {"runs": runs, "summary": summary(runs)}
    return emit(out, a.out, indent=1, default=float)
