"""Run every benchmark script and keep its JSON in --out (``make bench``).

Each ``benchmarks/bench_*.py`` prints one JSON object on stdout; it is saved
as ``OUT/<name>.json``. Benchmarks are not tests: they report medians, ratios
and long-run figures.

The speed figures are then gathered into ``benchmarks/results.json`` (one
file, stable keys; see :data:`SPEED_KEYS` and :data:`REPLAY_KEYS`) and printed
as a table: the keys of ``bench_speed.py`` (medians over its repetitions, with the
machine and drake version; the rows of the walking replay and of the Python time
per tick are put into the speed section's table), the largest passing plant
step of ``bench_plant_step.py`` and the sweep throughput of ``bench_sweep.py``,
from whichever of them ran. The other entries of ``results.json`` (the benchmark
sections with their conditions) are kept, except those that
:mod:`results_sections` makes from this run's outputs (the events, the faults,
the held-out robustness and events studies, the scenario files, the routes, the
estimation studies); ``make bench`` then writes ``RESULTS.md`` with
``make_results.py``.
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results.json"

#: The public keys of ``results.json`` (added to, never renamed).
SPEED_KEYS = (
    "plant_only_realtime_factor", "multibody_realtime_factor", "closed_loop_over_plant_only",
    "recording_realtime_factor", "recording_over_no_recording", "controller_tick_us",
    "gain_lookup_us", "gain_recompute_us", "recompute_over_lookup", "reduced_realtime_factor",
    "peak_rss_mb", "multibody_realtime_factor_baseline", "multibody_over_baseline",
    "baseline_commit", "largest_passing_plant_step_s", "sweep_runs_per_hour_per_worker",
    "sweep_runs_per_hour_1_worker", "sweep_runs_per_hour_2_workers",
    "sweep_2_over_1_workers", "plant_only_s_per_sim_s", "closed_loop_drake_s_per_sim_s",
    "closed_loop_python_s_per_sim_s", "closed_loop_over_plant_only_without_python")
#: Public keys of ``bench_speed.py`` added after :data:`SPEED_KEYS` (the
#: walking replay, the Python time per tick; with the ``tick_python_us_<system>``
#: keys), gathered the same way; ``make bench`` writes them into ``results.json``
#: and the speed section's table (:func:`results_sections.add_speed_rows`).
REPLAY_KEYS = (
    "walking_replay_realtime_factor", "closed_loop_over_walking_replay",
    "walking_replay_state_error", "tick_python_calls", "tick_python_timer_us_per_call",
    "tick_python_overhead_us")


def gather(out: Path) -> dict:
    """``results.json``: the speed keys from the benchmark outputs in ``out``
    (keys of a benchmark that did not run keep their earlier value)."""
    from importlib.metadata import version

    sys.path.insert(0, str(HERE))
    import results_sections as sections

    res = json.loads(RESULTS.read_text(encoding="utf-8")) if RESULTS.exists() else {}

    def load(name):
        f = out / f"{name}.json"
        return json.loads(f.read_text()) if f.exists() else None

    speed = load("speed")
    if speed is not None:
        res.update({k: v for k, v in speed.items()
                    if k in SPEED_KEYS or k in REPLAY_KEYS or k.startswith("tick_us_")
                    or k.startswith("tick_python_us_")
                    or k in ("machine", "drake", "package", "repeats", "seconds")})
        if isinstance(res.get("speed"), dict):  # the RESULTS.md section of these keys
            sections.add_speed_rows(res["speed"], speed)
            res["speed"]["measured"] = (f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
                                        f"drake {speed.get('drake', '?')}")
            res["speed"]["recorded"] = "make bench (benchmarks/bench_speed.py)"
    step = load("plant_step")
    if step is not None:
        res["largest_passing_plant_step_s"] = step.get("largest_passing_step_s")
    sweep = load("sweep")
    if sweep is not None:
        res.update({k: v for k, v in sweep.items() if k.startswith("sweep_")})
    drake = version("drake")
    for name, key, make in (("events", "load_events", sections.events_section),
                            ("faults", "faults", sections.faults_section),
                            ("robustness", "robustness", sections.robustness_section),
                            ("trim", "zmp_trim", sections.trim_section),
                            ("publish_confirmed", "publish_confirmed",
                             sections.publish_confirmed_section),
                            ("pair_test", "change_pair_test", sections.pair_test_section),
                            ("fsr_saturation", "fsr_saturation",
                             sections.fsr_saturation_section),
                            ("mass_calibration", "mass_calibration",
                             sections.mass_calibration_section),
                            ("events_study", "events_study", sections.events_study_section),
                            ("mu_sensitivity", "mu_sensitivity",
                             sections.mu_sensitivity_section),
                            ("scenarios", "scenario_files", sections.scenarios_section),
                            ("routes", "routes", sections.routes_section),
                            ("studies", "mass_accuracy", sections.studies_section)):
        data = load(name)
        if data is not None:  # the section made from the runs (replaces the old one)
            res[key] = make(data, drake)
    return res


def print_table(res: dict) -> None:
    flat = {k: v for k, v in res.items() if not (isinstance(v, dict) and "blocks" in v)}
    width = max(len(k) for k in flat)
    for k in sorted(flat):
        v = flat[k]
        if isinstance(v, float):
            v = f"{v:.4g}"
        elif isinstance(v, dict):
            v = json.dumps(v)
        print(f"  {k:<{width}}  {v}")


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
    res = gather(a.out)
    if res:
        RESULTS.write_text(json.dumps(res, indent=1, sort_keys=True, ensure_ascii=False) + "\n",
                           encoding="utf-8")
        print(f"== {RESULTS}")
        print_table(res)
        status |= subprocess.run([sys.executable, str(HERE / "make_results.py")]).returncode
    return status


if __name__ == "__main__":
    sys.exit(main())
