"""cartpush-drake: simulate scenarios, compute gain tables, show the models.

Bad input (a missing file, an unknown key, a wrong type, a negative mass...)
gives a one-line error on stderr and exit status 2, and writes nothing; a run
that fails inside the simulation gives one line and exit status 1
(``CARTPUSH_DEBUG=1`` shows the traceback).
"""

import argparse
import json
import logging
import math
import os
import signal
import sys
from pathlib import Path

#: The scenario ``make demo`` runs.
DEMO_SCENARIO = "fig8_experiment"

EXIT_USAGE = 2


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """One-line errors (exit 2) and the defaults shown in ``--help``."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", argparse.ArgumentDefaultsHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, exit 2 (argparse prints usage too)
        raise CliError(message)


def _parse_masses(text: str):
    import numpy as np

    parts = text.split(":")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise CliError(f"--masses must be LO:HI[:STEP] in kg, got {text!r}") from None
    if len(vals) == 1:
        vals = [vals[0], vals[0], 1.0]
    elif len(vals) == 2:
        vals.append(1.0)
    lo, hi, step = vals[:3]
    if len(vals) > 3 or lo < 0 or hi < lo or step <= 0:
        raise CliError(f"--masses must be LO:HI[:STEP] with 0 <= LO <= HI, STEP > 0; got {text!r}")
    return np.arange(lo, hi + 1e-9, step)


def _cmd_simulate(args) -> int:
    from cartpush_drake.reporting.outputs import check_output_dir, write_run
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import simulate

    scenario = load_scenario(args.scenario, allow_long=args.long_run)
    if args.duration is not None:
        if args.duration <= 0:
            raise CliError("--duration must be > 0 s")
        scenario.duration = args.duration
        scenario.validate(allow_long=args.long_run)
    check_output_dir(args.out, force=args.force)
    result = simulate(scenario, record=not args.no_recording)
    written = write_run(result, args.out)
    m = result.metrics
    print(f"{m['scenario']} ({m['model']}): {m['sim_time_s']:.2f} s simulated, "
          f"RTF {m['realtime_factor']:.2f}, fell: {m['fell']}")
    for w in m.get("warnings", []):
        print(f"cartpush-drake: warning: {w}", file=sys.stderr)
    for p in written:
        print(f"  {p}")
    return 0


def _cmd_gains(args) -> int:
    from cartpush_drake.preview import GainTable, PreviewConfig, compute_preview_gains
    from cartpush_drake.reporting.plotting import plot_gains

    config = PreviewConfig()
    if args.mass is not None:
        if args.mass < 0:
            raise CliError(f"--mass must be >= 0 kg, got {args.mass}")
        gains = compute_preview_gains(config, args.mass)
        if args.json or args.out is None:
            print(json.dumps(gains.to_json_dict()))
        if args.out is None:
            return 0
    masses = _parse_masses(args.masses)
    if args.out is None:
        raise CliError("gains: give --out DIR (or --mass M --json)")
    out = Path(args.out)
    table = GainTable(config, masses)
    out.mkdir(parents=True, exist_ok=True)
    table.save(out / "gain_table.json")
    plot_gains(table, out / "fig6_preview_gains.png")
    print(f"gain table {table.masses.min():g}-{table.masses.max():g} kg:")
    print(f"  {out / 'gain_table.json'}\n  {out / 'fig6_preview_gains.png'}")
    return 0


def _cmd_show_models(args) -> int:
    from cartpush_drake.reporting.outputs import check_output_dir
    from cartpush_drake.studies.show_models import show_models

    if not args.duration > 0:
        raise CliError(f"--duration must be > 0 s, got {args.duration}")
    out = check_output_dir(args.out, force=args.force)
    metrics = show_models(out, duration=args.duration)
    print(f"show-models: fell: {metrics.get('fell')}")
    print(f"  {out / 'recording.html'}\n  {out / 'metrics.json'}")
    return 0


def _cmd_demo(args) -> int:
    args.scenario = DEMO_SCENARIO
    args.duration = None
    args.no_recording = False
    args.force = False
    args.long_run = False
    return _cmd_simulate(args)


def _cmd_calibrate(args) -> int:
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.studies.calibrate import calibrate, fitted_mu, write_calibration

    scenario = load_scenario(args.scenario)
    if args.duration is not None and not args.duration > 0:
        raise CliError("--duration must be > 0 s")
    mu = None if args.mu_from is None else fitted_mu(args.mu_from, scenario.floor.kind)
    cal = calibrate(scenario, duration=args.duration, friction_coefficient=mu,
                    seed=args.seed)
    path = write_calibration(cal, args.out)
    print(f"calibrate {scenario.name}: baseline push {cal.baseline_force_N:.3f} N, "
          f"acceleration {cal.baseline_acc_mps2:+.4f} m/s², no-load ZMP offset "
          f"{1000 * cal.zmp_offset_x_m:+.2f} mm over {cal.steps} steps, mu "
          f"{cal.friction_coefficient:g}, seed {cal.random_seed}")
    print(f"  {path}")
    return 0


def _cmd_study(args) -> int:
    from cartpush_drake import studies
    from cartpush_drake.reporting.outputs import check_output_dir

    if args.name not in studies.STUDY_NAMES:
        raise CliError(f"unknown study {args.name!r}; one of {', '.join(studies.STUDY_NAMES)}")
    if args.seeds is not None and args.name not in studies.SEEDED_STUDIES:
        raise CliError("--seeds applies to the robustness and events studies only")
    limit = 100 if args.name == "robustness" else 1000
    if args.seeds is not None and not 1 <= args.seeds <= limit:
        raise CliError(f"--seeds must be 1..{limit}, got {args.seeds}")
    _check_engine_arguments(args)
    from cartpush_drake.studies.common import configure_engine

    configure_engine(args.workers, args.scheduler)
    return studies.run_study(args.name, check_output_dir(args.out, force=args.force),
                             quick=args.quick, seeds=args.seeds)


def _cmd_sweep(args) -> int:
    from cartpush_drake.sweep import check_sweep_dir, load_sweep, run_sweep

    _check_engine_arguments(args)
    sweep = load_sweep(args.sweep)
    items = sweep.scenarios()  # every run validated before anything is written
    check_sweep_dir(args.out, force=args.force)
    result = run_sweep(sweep, args.out, workers=args.workers, scheduler=args.scheduler,
                       progress=not args.quiet, force=args.force)
    print(f"sweep {Path(args.sweep).name}: {len(items)} runs: {result.count('ok')} ok, "
          f"{result.count('fell')} fell, {result.count('error')} error; "
          f"{result.executed} run now, {result.skipped} finished before")
    print(f"  {result.table}")
    return 0


def _cmd_plan(args) -> int:
    from cartpush_drake.reporting.outputs import check_output_dir
    from cartpush_drake.studies.route_planning import plan

    if not (math.isfinite(args.load) and args.load >= 0):
        raise CliError(f"--load must be >= 0 kg, got {args.load}")
    if not all(math.isfinite(v) for v in args.goal):
        raise CliError(f"--goal needs three finite numbers X Y HEADING, got {args.goal}")
    out = check_output_dir(args.out, force=args.force)
    route, written = plan(args.map, args.load, args.goal, out, base=args.scenario)
    feasible = ", ".join(f"{100 * float(k):g} cm {'no faster route' if v is None else f'{v:.0f} s'}"
                         for k, v in sorted(route.gaits.items()))
    print(f"plan {Path(args.map).name}: {args.load:g} kg with "
          f"{100 * route.step_length:g} cm steps, {route.length_m:.2f} m in {route.time_s:.0f} s, "
          f"{len(route.waypoints)} waypoints ({feasible}); planned in "
          f"{route.planning_time_s:.2f} s")
    for p in written:
        print(f"  {p}")
    return 0


def _cmd_feasibility(args) -> int:
    from cartpush_drake import feasibility
    from cartpush_drake.sweep import check_sweep_dir

    _check_engine_arguments(args)
    config = feasibility.FeasibilityConfig.quick() if args.quick \
        else feasibility.FeasibilityConfig()
    out = check_sweep_dir(args.out, force=args.force)
    table = feasibility.run(out, config, workers=args.workers, scheduler=args.scheduler,
                            progress=not args.quiet)
    print(f"feasibility: {len(table['cells'])} cells, {table['runs_total']} runs "
          f"({table['runs_executed']} run now) in {table['wall_time_s']:.0f} s on "
          f"{table['workers']} workers")
    for c in table["cells"]:
        v = "none" if c["max_load_kg"] is None else \
            f"{'at least ' if c['capped'] else ''}{c['max_load_kg']:g} kg"
        print(f"  C_rr {c['c_rr']:<5g} slope {c['slope_deg']:+5.1f}° step "
              f"{100 * c['step_length_m']:g} cm: {v} ({c['runs']} runs)")
    print(f"  {out / feasibility.JSON_NAME}")
    return 0


def _cmd_diagram(args) -> int:
    from cartpush_drake.diagrams.picture import write_picture
    from cartpush_drake.scenario import load_scenario

    if not 1 <= args.depth <= 10:
        raise CliError(f"--depth must be 1..10, got {args.depth}")
    scenario = load_scenario(args.scenario, allow_long=True)
    path, note = write_picture(scenario, args.out, max_depth=args.depth)
    if note:
        print(f"cartpush-drake: note: {note}", file=sys.stderr)
    print(f"  {path}")
    return 0


def _cmd_scenarios(args) -> int:
    from cartpush_drake import DIAGRAMS_DIR
    from cartpush_drake.scenario import bundled_scenarios, load_scenario

    for path in bundled_scenarios():  # the bases of diagrams/base/ are not runnable
        name = str(path.relative_to(DIAGRAMS_DIR).with_suffix(""))
        s = load_scenario(path)
        print(f"{name:32s} {s.model:9s} {s.duration:5.1f} s  {s.description}")
    return 0


def _add_engine_arguments(parser) -> None:
    """The options of the commands that run on the sweep engine (a resumable
    output folder)."""
    parser.add_argument("--workers", type=int, default=None,
                        help="local worker processes (none given: one per core)")
    parser.add_argument("--scheduler", default=None, metavar="ADDR",
                        help="use a running Dask scheduler (tcp://HOST:8786) instead")
    parser.add_argument("--force", action="store_true",
                        help="write into --out even if it is not a sweep output folder")
    parser.add_argument("--quiet", action="store_true", default=argparse.SUPPRESS,
                        help="no progress bar nor messages on stderr but errors")


def _check_engine_arguments(args) -> None:
    if args.workers is not None and args.scheduler:
        raise CliError("give --workers or --scheduler, not both")
    if args.workers is not None and not 1 <= args.workers <= 1024:
        raise CliError(f"--workers must be 1..1024, got {args.workers}")


def build_parser() -> argparse.ArgumentParser:
    from cartpush_drake import __version__

    p = _Parser(prog="cartpush-drake", description=__doc__.splitlines()[0])
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    p.add_argument("--quiet", action="store_true", help="no messages on stderr but errors")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = False

    sc = sub.add_parser("scenarios", help="list the bundled scenarios with their descriptions")
    sc.set_defaults(func=_cmd_scenarios)

    s = sub.add_parser("simulate", help="run a scenario file, write metrics and plots")
    s.add_argument("scenario", help="scenario YAML file, or the name of a bundled one "
                   "(e.g. fig8_experiment; see diagrams/)")
    s.add_argument("--out", required=True, help="output folder")
    s.add_argument("--force", action="store_true",
                   help="replace --out even if it is not an output folder of cartpush-drake")
    s.add_argument("--duration", type=float, default=None, help="override the duration [s]")
    s.add_argument("--long-run", action="store_true",
                   help="allow a duration over 600 s or more than 100 load events")
    s.add_argument("--no-recording", action="store_true",
                   help="multibody: skip the Meshcat recording")
    s.set_defaults(func=_cmd_simulate)

    g = sub.add_parser("gains", help="preview-gain table and the Fig. 6 plot")
    g.add_argument("--masses", default="0:8", help="LO:HI[:STEP] load masses [kg]")
    g.add_argument("--mass", type=float, default=None, help="one mass [kg]")
    g.add_argument("--json", action="store_true", help="print the gains of --mass as JSON")
    g.add_argument("--out", default=None, help="output folder")
    g.set_defaults(func=_cmd_gains)

    m = sub.add_parser("show-models", help="NAO standing holding the cart, as a recording")
    m.add_argument("--out", required=True, help="output folder")
    m.add_argument("--force", action="store_true",
                   help="replace --out even if it is not an output folder of cartpush-drake")
    m.add_argument("--duration", type=float, default=2.0, help="simulated time [s]")
    m.set_defaults(func=_cmd_show_models)

    d = sub.add_parser("demo", help=f"run diagrams/{DEMO_SCENARIO}")
    d.add_argument("--out", default="outputs/demo", help="output folder")
    d.set_defaults(func=_cmd_demo)

    c = sub.add_parser("calibrate", help="walk with the empty cart, write the estimator's "
                       "calibration file")
    c.add_argument("scenario", help="scenario YAML file or bundled name (its loads are removed)")
    c.add_argument("--out", required=True, help="calibration file to write (JSON)")
    c.add_argument("--duration", type=float, default=None,
                   help="walk duration [s] (default: the scenario's)")
    c.add_argument("--seed", type=int, default=None,
                   help="the calibration walk's random_seed (default: the scenario's + 1, "
                        "so the runs that use the file do not share its noise)")
    c.add_argument("--mu-from", default=None, metavar="IDENTIFY_MU_JSON",
                   help="take mu from `study identify-mu` output (the scenario's floor)")
    c.set_defaults(func=_cmd_calibrate)

    st = sub.add_parser("study", help="the studies (mass-accuracy, identify-mu, slope, "
                                      "robustness, events, push-recovery)")
    st.add_argument("name", help="mass-accuracy | identify-mu | slope | robustness | events | "
                                 "push-recovery")
    st.add_argument("--out", required=True, help="output folder")
    st.add_argument("--force", action="store_true",
                   help="replace --out even if it is not an output folder of cartpush-drake")
    st.add_argument("--quick", action="store_true", help="a short version (for tests)")
    st.add_argument("--seeds", type=int, default=None,
                    help="robustness: reporting seeds per load (default 40; quick 2); "
                         "events: runs (default 40; quick 3)")
    st.add_argument("--workers", type=int, default=None,
                    help="local Dask worker processes for the runs (none given: 2)")
    st.add_argument("--scheduler", default=None, metavar="ADDR",
                    help="run the study's simulations on a running Dask scheduler")
    st.set_defaults(func=_cmd_study)

    sw = sub.add_parser("sweep", help="run a sweep file (a base scenario and its overrides) "
                        "on Dask; resumable")
    sw.add_argument("sweep", metavar="SWEEP", help="sweep YAML file (see diagrams/sweeps/)")
    sw.add_argument("--out", required=True, help="output folder (continued, never replaced)")
    _add_engine_arguments(sw)
    sw.set_defaults(func=_cmd_sweep)

    dg = sub.add_parser("diagram", help="the picture of a scenario's Drake diagram "
                        "(Graphviz: .svg, .png, .pdf or .dot)")
    dg.add_argument("scenario", help="scenario YAML file, or the name of a bundled one")
    dg.add_argument("--out", required=True, help="output file: diagram.svg, .png, .pdf or .dot")
    dg.add_argument("--depth", type=int, default=1,
                    help="levels of subsystems drawn (1: the top diagram's systems)")
    dg.set_defaults(func=_cmd_diagram)

    pl = sub.add_parser("plan", help="the fastest route of the loaded cart across a floor "
                        "map that the feasibility map says the robot carries it on")
    pl.add_argument("map", help="map file (YAML: area, floor patches, obstacles; e.g. "
                    "diagrams/maps/carpet_room.yml)")
    pl.add_argument("--load", type=float, required=True, help="the load on the cart [kg]")
    pl.add_argument("--goal", type=float, nargs=3, required=True,
                    metavar=("X", "Y", "HEADING"),
                    help="the cart frame's goal: x [m], y [m], heading [deg] (world frame: x "
                    "forward from the robot's start, y left)")
    pl.add_argument("--scenario", default="route_locomanip",
                    help="the multibody scenario whose robot and cart are planned for")
    pl.add_argument("--out", required=True, help="output folder")
    pl.add_argument("--force", action="store_true",
                    help="replace --out even if it is not an output folder of cartpush-drake")
    pl.set_defaults(func=_cmd_plan)

    fe = sub.add_parser("feasibility", help="the largest safe load by floor, slope and step "
                        "length (every load of a 1 kg grid over 5 seeds, on the sweep engine)")
    fe.add_argument("--out", required=True, help="output folder (continued, never replaced)")
    fe.add_argument("--quick", action="store_true",
                    help="the short map (C_rr 0.07, 0/+5 deg, 3 cm steps; 0 and 4 kg, 2 seeds)")
    _add_engine_arguments(fe)
    fe.set_defaults(func=_cmd_feasibility)
    return p


class _StderrHandler(logging.StreamHandler):
    """A logging handler on whatever ``sys.stderr`` is at each message (not the
    stream of the first call: a caller may have replaced it since)."""

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value):
        pass


def _configure_logging(quiet: bool) -> None:
    """The package's messages on stderr, one line each (none with --quiet)."""
    log = logging.getLogger("cartpush_drake")
    log.setLevel(logging.WARNING if quiet else logging.INFO)
    if not any(getattr(h, "_cartpush", False) for h in log.handlers):
        handler = _StderrHandler()
        handler.setFormatter(logging.Formatter("cartpush-drake: %(message)s"))
        handler._cartpush = True
        log.addHandler(handler)
        log.propagate = False


def main(argv=None) -> int:
    """Entry point of the ``cartpush-drake`` console script."""
    from cartpush_drake.scenario import ScenarioError

    stopped_by = {"signal": signal.SIGINT}

    def terminate(signum, frame):  # SIGTERM: the same clean stop as Ctrl-C
        stopped_by["signal"] = signum
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, terminate)
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        _configure_logging(quiet=getattr(args, "quiet", False))
        if getattr(args, "func", None) is None:  # a bare call: what can I do?
            parser.print_help()
            return EXIT_USAGE
        return args.func(args)
    except (CliError, ScenarioError) as e:
        print(f"cartpush-drake: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except (OSError, ValueError) as e:
        msg = " ".join(str(e).split())
        print(f"cartpush-drake: error: {msg}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt as e:
        sig = signal.Signals(stopped_by["signal"])
        detail = getattr(e, "detail", None)  # a sweep keeps its finished runs
        print(f"cartpush-drake: interrupted ({sig.name}); "
              f"{detail or 'nothing was written, the earlier outputs are unchanged'}",
              file=sys.stderr)
        return 128 + int(sig)
    except Exception as e:  # a failure inside a run (e.g. the contact solver)
        if os.environ.get("CARTPUSH_DEBUG"):
            raise
        msg = " ".join(str(e).split()) or type(e).__name__
        print(f"cartpush-drake: error: run failed ({type(e).__name__}): {msg} "
              "[set CARTPUSH_DEBUG=1 for the traceback]", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
