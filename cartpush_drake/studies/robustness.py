"""robustness: the Fig. 8 protocol, held out, on worlds that are not the controller's model.

Each run walks ``diagrams/study_robustness.yaml`` (the empty cart, then a
load; realistic sensors; the ``plant:`` realism on; the default robot side:
the estimated mass and the change detector's trigger) with its own
``random_seed`` from the reporting range
(:data:`~cartpush_drake.studies.common.REPORTING_SEEDS`), which draws the link
masses and CoMs of the simulated NAO, every sensor error and the load time.
Nothing of the robot side was chosen on these seeds (the seed split and what
was chosen on the tuning seeds are written into ``robustness.json``).

* **Load time**: uniform over one whole gait cycle (two steps) after the
  baseline, from ``load.time`` (7.65 s) on; ``load_phase`` is the fraction of
  the cycle (0..1).
* **The unknown floor**: run ``k`` of a load rolls the cart on floor
  ``k mod 10`` (``plant.floor_seed = 7000 + k mod 10``: the plant's rolling
  coefficient is drawn from it, ``plant_c_rr`` in the metrics). The robot
  does not know it: its ``robot.mu`` is the floor's own identification
  (:mod:`~cartpush_drake.studies.floors`), the
  least-squares fit (:func:`~cartpush_drake.studies.identify_mu.fit_mu`, as
  Hawley & Suleiman's Fig. 3 with least squares) of the observer's force rise
  on two runs with known loads (2 and 4 kg at a step boundary, the known
  load compensated, tuning seeds, a walk that ends with the after-window),
  refined through the robot's own estimator: scaled by the least-squares
  ratio of its estimates to the same known loads put on unannounced
  (:func:`~cartpush_drake.studies.floors.refined_floor`, two more runs on
  tuning seeds).
* **Failures**: a run fails if it fell, if it is not ``success`` (fell, or the
  true centre of pressure outside the hull of the touching contact points for
  more than 0.05 s), if the local ZMP never returns (``return_time_s`` None)
  or if it has a false trigger. Every statistic counts the failed runs: an
  error or a time a run does not have counts as +inf.

Per load the study writes ``n``, the failures by cause with their seeds, the
median and 90th percentile of the absolute mass error (the estimate at the end) over all
runs, the false triggers per 10 runs, the first published estimate's error,
the return times, the smallest true-CoP margin over the successes and whether
every success keeps 5 mm; per floor the true rolling coefficient, the mu
identified and its error. ``robustness.json`` writes +inf as the string
``"inf"``. ``robustness.png`` shows the distributions per load and the floors'
identification.
"""

from __future__ import annotations

import dataclasses as dc
import math
from pathlib import Path

import numpy as np

from cartpush_drake.scenario import load_scenario, resolve_robot
from cartpush_drake.studies.common import (
    REPORTING_SEEDS,
    json_infs,
    pool_map,
    quantile,
    seed_split,
    shared_engine,
)
from cartpush_drake.studies.floors import (
    FLOOR_SEED_BASE,
    N_FLOORS,
    REFINE_SEED_OFFSET,
    IdentifyRun,
    identify_refined,
    place_on_floor,
)

#: The JSON file the study writes.
JSON_NAME = "robustness.json"

#: The base scenario.
SCENARIO = "study_robustness.yaml"

#: Loads [kg] and seeds per load of the full study.
LOADS = (2.0, 5.0, 8.0)
SEEDS = 40

#: The known loads of a floor's mu identification [kg].
IDENTIFY_LOADS = (2.0, 4.0)

#: Seeds: reporting run ``k`` of load ``i`` has ``REPORTING_BASE + 100 i + k``;
#: identification run ``j`` of floor ``f`` has ``IDENTIFY_BASE + 10 f + j``.
REPORTING_BASE = REPORTING_SEEDS[0]
IDENTIFY_BASE = 3000

#: The failure causes, in the order they are reported.
CAUSES = ("fell", "not_success", "never_returned", "false_trigger")

#: Targets the study reports against.
TARGET_MASS_REL_P90 = 0.10
TARGET_MASS_REL_MEDIAN = 0.05
TARGET_FALSE_TRIGGERS_PER_10 = 1.0
TARGET_COP_MARGIN_M = 0.005
NO_FAILURE_LOADS = (2.0, 5.0)


@dc.dataclass
class RobustnessRun:
    """One reported run.

    Args:
        load_kg: the load put on the cart [kg].
        seed: the run's ``random_seed`` (link masses and CoMs, sensor errors).
        quick: the short version (the walk ends 6 s after the load).
        floor_seed: ``plant.floor_seed``, the floor the cart rolls on (−1: the
            run's seed).
        mu: the robot's ``robot.mu`` [-] (None: the scenario's).
        load_time: when the load is put on [s] (None: the scenario's ``load.time``).
        floor: the floor's index (recorded only).
        mass_calibration: the robot's ``estimator.mass_calibration`` (its
            floor's identification; empty: none).
    """

    load_kg: float
    seed: int
    quick: bool = False
    floor_seed: int = -1
    mu: float | None = None
    load_time: float | None = None
    floor: int = -1
    mass_calibration: list = dc.field(default_factory=list)


def gait_cycle(s) -> tuple[float, float]:
    """``(start, length)`` of the window the load time is drawn from [s]: the
    scenario's ``load.time`` (a step boundary after the baseline) and one
    whole gait cycle, two steps."""
    return float(s.load.time), 2.0 * s.walk.step_period


def draw_load_time(seed: int, start: float, cycle: float) -> tuple[float, float]:
    """``(time [s], phase [0, 1))``: the load time of the run of ``seed``,
    uniform over ``[start, start + cycle)`` (its own random stream, so the
    draw does not depend on the other uses of the seed)."""
    phase = float(np.random.default_rng([0x10AD, int(seed)]).random())
    return start + phase * cycle, phase


def seed_run(load_kg: float, seed: int, floor: int, mu: float | None = None) -> RobustnessRun:
    """The run of ``seed`` with ``load_kg`` [kg] on floor ``floor`` (its
    ``plant.floor_seed``), the robot told ``mu`` (None: the scenario's), the
    load at the seed's own time in the gait cycle (:func:`draw_load_time`):
    a run as the study makes it, e.g. on a tuning seed."""
    start, cycle = gait_cycle(load_scenario(SCENARIO))
    t, _ = draw_load_time(seed, start, cycle)
    return RobustnessRun(load_kg, seed, floor_seed=FLOOR_SEED_BASE + floor, mu=mu,
                         load_time=t, floor=floor)


def study_scenario(run: RobustnessRun):
    """The scenario of one run: the study file with the run's load, load time,
    seed, floor and the robot's mu (the quick version ends 6 s after the load)."""
    s = load_scenario(SCENARIO)
    s.random_seed = run.seed
    s.load.mass_kg = run.load_kg
    if run.load_time is not None:
        s.load.time = run.load_time
    place_on_floor(s, run.floor_seed)  # and that floor's robot
    if run.mu is not None:
        s.robot.mu = run.mu
    if run.mass_calibration:
        s.estimator.mass_calibration = [list(p) for p in run.mass_calibration]
    if run.quick:
        s.duration = s.load.time + 6.0
    s.name = f"robustness_{run.load_kg:g}kg_seed{run.seed}"
    s = resolve_robot(s)
    s.validate()
    return s


def _event(m: dict) -> dict:
    return (m.get("events") or [{}])[0]


def run_case(run: RobustnessRun) -> dict:
    """Simulates one reported run and returns its figures (plain types)."""
    from cartpush_drake.simulation import simulate

    s = study_scenario(run)
    start, cycle = gait_cycle(load_scenario(SCENARIO))
    m = simulate(s).metrics
    ev = _event(m)
    no_load = m.get("zmp_offset_x_before_m")
    est = ev.get("estimate_kg", m.get("mass_estimate_kg"))
    first = ev.get("first_estimate_kg")
    rec = {"load_kg": run.load_kg, "seed": run.seed, "floor": run.floor,
           "floor_seed": run.floor_seed, "mu_robot": s.robot.mu,
           "mass_calibration": [list(p) for p in s.estimator.mass_calibration],
           "plant_c_rr": m.get("plant_c_rr"), "load_time_s": s.load.time,
           "load_phase": (s.load.time - start) / cycle,
           "fell": bool(m["fell"]), "fall_time_s": m["fall_time_s"],
           "success": m.get("success"), "cop_margin_min_m": m.get("cop_margin_min_m"),
           "cop_margin_min_time_s": m.get("cop_margin_min_time_s"),
           "cop_outside_longest_s": m.get("cop_outside_longest_s"),
           "cop_edge_longest_s": m.get("cop_edge_longest_s"),
           "cop_edge_fraction": m.get("cop_edge_fraction"),
           "zmp_margin_min_m": m.get("zmp_margin_min_m"),
           "trigger_time_s": m["trigger_time_s"], "detection_time_s": ev.get("detection_time_s"),
           "mass_estimate_kg": est,
           "mass_error_rel": None if est is None else (est - run.load_kg) / run.load_kg,
           "first_estimate_kg": first, "first_estimate_time_s": ev.get("first_estimate_time_s"),
           "first_estimate_error_rel": (None if first is None
                                        else (first - run.load_kg) / run.load_kg),
           "return_time_s": ev.get("return_time_s"),
           "robot_view_return_time_s": ev.get("robot_view_return_time_s"),
           "deviation_peak_m": ev.get("deviation_peak_m"),
           "deviation_p95_m": ev.get("deviation_p95_m"),
           "false_triggers": int(m.get("false_triggers") or 0),
           "false_trigger_times_s": m.get("false_trigger_times_s", []),
           "realtime_factor": m["realtime_factor"], "warnings": m.get("warnings", [])}
    final = m.get("zmp_offset_x_final_m")
    rec["final_offset_mm"] = (None if m["fell"] or final is None or no_load is None
                              else 1e3 * (final - no_load))
    loaded, pred = m.get("zmp_offset_x_loaded_m"), m.get("predicted_zmp_offset_x_hand_m")
    rec["shift_over_prediction"] = (None if loaded is None or no_load is None or not pred
                                    else (loaded - no_load) / pred)
    if m["fell"]:
        rec["fall"] = {"time_after_load_s": m["fall_time_s"] - s.load.time,
                       "before_trigger": (m["trigger_time_s"] is None
                                          or m["fall_time_s"] < m["trigger_time_s"]),
                       "estimate_kg": est}
    rec["failure_causes"] = failure_causes(rec)
    return rec


def failure_causes(rec: dict) -> list[str]:
    """The causes (:data:`CAUSES`) for which a run record counts as failed:
    ``fell``; ``not_success`` (its ``success`` is not True); ``never_returned``
    (no ``return_time_s``); ``false_trigger`` (``false_triggers`` > 0)."""
    causes = []
    if rec["fell"]:
        causes.append("fell")
    if rec.get("success") is not True:
        causes.append("not_success")
    if rec.get("return_time_s") is None:
        causes.append("never_returned")
    if (rec.get("false_triggers") or 0) > 0:
        causes.append("false_trigger")
    return causes


def _abs_or_inf(x) -> float:
    return math.inf if x is None else abs(float(x))


def _stats(values) -> dict:
    """Median, 90th percentile and worst (+inf entries kept: see :func:`quantile`)."""
    v = list(values)
    return {"median": quantile(v, 0.5), "p90": quantile(v, 0.9),
            "worst": max(v) if v else None}


def summarise(load: float, recs: list[dict]) -> dict:
    """One load's entry of ``robustness.json`` (every statistic over all its
    runs, failures included; +inf as computed: :func:`run` writes it as ``"inf"``)."""
    for r in recs:
        r["failure_causes"] = failure_causes(r)
    n = len(recs)
    failed = [r for r in recs if r["failure_causes"]]
    successes = [r for r in recs if r.get("success") is True]
    err = _stats(_abs_or_inf(r["mass_error_rel"]) for r in recs)
    first = _stats(_abs_or_inf(r["first_estimate_error_rel"]) for r in recs)
    ret = _stats(math.inf if r["return_time_s"] is None else r["return_time_s"] for r in recs)
    off = [abs(r["final_offset_mm"]) for r in recs if r["final_offset_mm"] is not None]
    shift = [r["shift_over_prediction"] for r in recs if r["shift_over_prediction"] is not None]
    margins = [r["cop_margin_min_m"] for r in successes if r["cop_margin_min_m"] is not None]
    delays = [r["first_estimate_time_s"] - r["load_time_s"] for r in recs
              if r.get("first_estimate_time_s") is not None]
    ft = sum(r["false_triggers"] for r in recs)
    ft10 = 10.0 * ft / n if n else None
    entry = {
        "mass_kg": load, "n": n, "failures": len(failed),
        "failed_seeds": [r["seed"] for r in failed],
        "failures_by_cause": {c: {"n": sum(c in r["failure_causes"] for r in recs),
                                  "seeds": [r["seed"] for r in recs if c in r["failure_causes"]]}
                              for c in CAUSES},
        "falls": sum(r["fell"] for r in recs),
        "mass_error_rel_median": err["median"], "mass_error_rel_p90": err["p90"],
        "mass_error_rel_worst": err["worst"],
        "first_estimate_error_rel_median": first["median"],
        "first_estimate_error_rel_p90": first["p90"],
        "first_estimate_delay_s_median": float(np.median(delays)) if delays else None,
        "false_triggers": ft, "false_triggers_per_10_runs": ft10,
        "return_time_s_median": ret["median"], "return_time_s_p90": ret["p90"],
        "return_time_s_worst": ret["worst"],
        "returned": sum(r["return_time_s"] is not None for r in recs),
        "successes": len(successes),
        "cop_margin_min_m_over_successes": min(margins) if margins else None,
        "cop_margin_5mm_every_success": bool(successes) and len(margins) == len(successes)
        and min(margins) >= TARGET_COP_MARGIN_M,
        "cop_edge_longest_s_max": max((r["cop_edge_longest_s"] for r in recs
                                       if r.get("cop_edge_longest_s") is not None),
                                      default=None),
        "cop_edge_fraction_median": quantile([r["cop_edge_fraction"] for r in recs
                                              if r.get("cop_edge_fraction") is not None], 0.5),
        "final_offset_mm_median": float(np.median(off)) if off else None,
        "final_offset_mm_p90": quantile(off, 0.9),
        "shift_over_prediction_median": float(np.median(shift)) if shift else None,
        "fall_details": [{"seed": r["seed"], **r.get("fall", {})} for r in recs if r["fell"]],
        "failure_details": [{"seed": r["seed"], "causes": r["failure_causes"],
                             "fall_time_s": r["fall_time_s"],
                             "cop_outside_longest_s": r.get("cop_outside_longest_s"),
                             "false_trigger_times_s": r.get("false_trigger_times_s"),
                             "load_phase": r["load_phase"], "floor": r["floor"]}
                            for r in failed],
        "runs": recs,
    }
    entry["targets"] = load_targets(entry)
    return entry


def _le(x, limit) -> bool:
    return x is not None and x <= limit


def load_targets(entry: dict) -> dict:
    """One load's targets: no failure (asked at 2 and 5 kg), the absolute mass error
    median <= 5 % and p90 <= 10 % (failures as +inf), <= 1 false trigger per
    10 runs."""
    return {"no_failure": entry["failures"] == 0,
            "mass_error_median_within_5pct": _le(entry["mass_error_rel_median"],
                                                 TARGET_MASS_REL_MEDIAN),
            "mass_error_p90_within_10pct": _le(entry["mass_error_rel_p90"],
                                               TARGET_MASS_REL_P90),
            "false_triggers_within_1_per_10_runs": _le(entry["false_triggers_per_10_runs"],
                                                       TARGET_FALSE_TRIGGERS_PER_10)}


def study_targets(entries: list[dict]) -> dict:
    """The study's targets: no failure at 2 and 5 kg; the mass error and the
    false triggers at every load (8 kg: its failures are reported, not a target)."""
    return {
        "no_failure_at_2_and_5_kg": all(e["targets"]["no_failure"] for e in entries
                                        if e["mass_kg"] in NO_FAILURE_LOADS),
        "mass_error_median_within_5pct": all(e["targets"]["mass_error_median_within_5pct"]
                                             for e in entries),
        "mass_error_p90_within_10pct": all(e["targets"]["mass_error_p90_within_10pct"]
                                           for e in entries),
        "false_triggers_within_1_per_10_runs": all(
            e["targets"]["false_triggers_within_1_per_10_runs"] for e in entries),
    }


def plan_runs(quick: bool, seeds: int | None, loads, identify_compensated: bool = True
              ) -> tuple[list[IdentifyRun], list[RobustnessRun]]:
    """The identification runs (the floors the reported runs use, two known
    loads each; ``identify_compensated``: with the known load compensated) and
    the reported runs without their mu (set from the floors)."""
    n = seeds or (2 if quick else SEEDS)
    if not 1 <= n <= 100:
        raise ValueError(f"robustness: seeds per load must be 1..100, got {n}")
    start, cycle = gait_cycle(load_scenario(SCENARIO))
    runs = []
    for i, m in enumerate(loads):
        for k in range(n):
            seed = REPORTING_BASE + 100 * i + k
            t, _ = draw_load_time(seed, start, cycle)
            f = k % N_FLOORS
            runs.append(RobustnessRun(m, seed, quick=quick, floor_seed=FLOOR_SEED_BASE + f,
                                      load_time=t, floor=f))
    floors = sorted({r.floor for r in runs})
    ident = [IdentifyRun(f, m, IDENTIFY_BASE + 10 * f + j, quick=quick,
                         compensate=identify_compensated)
             for f in floors for j, m in enumerate(IDENTIFY_LOADS)]
    return ident, runs


def run(quick: bool = False, seeds: int | None = None, loads=None,
        identify_compensated: bool = True, calibrate_mass: bool = True) -> tuple[dict, dict]:
    """The study: ``seeds`` reporting seeds (default 40; quick 2) per load of
    ``loads`` (default 2, 5, 8 kg; quick 5 kg), each on its floor with the mu
    of that floor's identification (no compensation in the identification
    runs; ``identify_compensated``: the known load compensated);
    ``calibrate_mass``: the robot's ``estimator.mass_calibration`` is that
    floor's too (the refinement runs' pairs, ``floors.refined_floor``)."""
    loads = tuple(loads or ((5.0,) if quick else LOADS))
    ident, runs = plan_runs(quick, seeds, loads, identify_compensated)
    with shared_engine():
        floors = {k[1]: v for k, v in identify_refined(ident, pool_map, "robustness").items()}
        for r in runs:
            r.mu = floors[r.floor]["mu_identified"]  # None (no valid run): the scenario's
            if calibrate_mass:
                r.mass_calibration = floors[r.floor].get("mass_calibration") or []
        recs = pool_map(run_case, runs, desc="robustness")
    entries = [summarise(m, [r for r in recs if r["load_kg"] == m]) for m in loads]
    targets = study_targets(entries)
    base = load_scenario(SCENARIO)
    start, cycle = gait_cycle(base)
    n = len(runs) // len(loads)
    tuning = [r.seed for r in ident] + [r.seed + REFINE_SEED_OFFSET for r in ident]
    out = {"study": "robustness", "quick": quick, "scenario": SCENARIO, "seeds": n,
           "identify_compensated": identify_compensated, "identify_refined": True,
           "calibrate_mass": calibrate_mass,
           "seed_split": seed_split(tuning, [r.seed for r in runs]),
           "floors": list(floors.values()),
           "load_time_window_s": [start, start + cycle],
           "definitions": {
               "failure": "fell; or not success (fell, or the true CoP outside the hull of "
                          "the touching contact points for more than 0.05 s); or the ZMP "
                          "never back (return_time_s None); or a false trigger",
               "mass_error_rel": "|estimate - true| / true, the last estimate of the run "
                                 "(+inf: no estimate)",
               "first_estimate_error_rel": "|first estimate published after the load - "
                                           "true| / true (+inf: none)",
               "return_time_s": "from the load until the local deviation of the true CoP "
                                "stays within 3 mm of the no-load value (+inf: never)",
               "load_phase": "(load time - window start) / one gait cycle (two steps); "
                             "the load time is uniform over the cycle",
               "floors": f"run k of a load walks on floor k mod {N_FLOORS} (plant.floor_seed "
                         f"{FLOOR_SEED_BASE} + k mod {N_FLOORS}); the robot's mu is that "
                         "floor's least-squares fit of the observer's force rise on runs "
                         f"with known loads {', '.join(f'{m:g}' for m in IDENTIFY_LOADS)} kg "
                         + ("(the known load compensated from its time on"
                            if identify_compensated else "(scheduler.trigger none")
                         + ", tuning seeds), refined: scaled by sum(m_est m)/sum(m^2) of "
                         "the robot's own estimates on runs with the same loads put on "
                         "unannounced (the default robot side told the fit; tuning seeds "
                         f"{REFINE_SEED_OFFSET} on)",
               "p90": "90th percentile (linear interpolation; inf when it falls on or next "
                      "to an infinite entry)",
               "inf": "+inf is written as the string \"inf\" (JSON has no infinity)"},
           "realism": {"plant": dc.asdict(base.plant), "sensors": dc.asdict(base.sensors)},
           "loads": entries, "targets": targets, "all_within_target": all(targets.values())}
    return json_infs(out), {}


def _num(x) -> float:
    """A JSON figure as a float for the plots (``"inf"``: inf, None: NaN)."""
    if x == "inf":
        return math.inf
    return math.nan if x is None else float(x)


def plot(out: dict, extra: dict, folder: Path) -> None:
    """``robustness.png``: each run's figure per load (failed runs red, +inf
    drawn at the top edge), the targets, and the floors' identification."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = (("mass_error_rel", 100.0, "|mass error| [%]", TARGET_MASS_REL_P90 * 100),
              ("first_estimate_error_rel", 100.0, "|first estimate error| [%]", 20.0),
              ("return_time_s", 1.0, "ZMP back after the load [s]", None),
              ("cop_margin_min_m", 1e3, "true-CoP margin min [mm]", TARGET_COP_MARGIN_M * 1e3))
    fig, axes = plt.subplots(1, len(panels) + 1, figsize=(4 * (len(panels) + 1), 3.8))
    loads = [e["mass_kg"] for e in out["loads"]]
    for ax, (key, scale, label, line) in zip(axes, panels, strict=False):
        finite_max = 0.0
        pts = []
        for i, e in enumerate(out["loads"]):
            for j, r in enumerate(e["runs"]):
                v = _num(r[key])
                if key != "cop_margin_min_m":
                    v = math.inf if math.isnan(v) else abs(v)
                v *= scale
                if math.isfinite(v):
                    finite_max = max(finite_max, v)
                x = i + (j / max(1, len(e["runs"]) - 1) - 0.5) * 0.3
                pts.append((x, v, bool(r["failure_causes"])))
        top = 1.15 * max(finite_max, line or 0.0, 1e-3)
        for x, v, failed in pts:
            if math.isnan(v):
                continue
            shown = v if math.isfinite(v) else top
            ax.plot(x, shown, "x" if not math.isfinite(v) else ".",
                    color="C3" if failed else "C0", alpha=0.7)
        if line is not None:
            ax.axhline(line, color="k", lw=0.8, ls="--")
        if key != "cop_margin_min_m":
            ax.set_ylim(0.0, 1.05 * top)
        ax.set_xticks(range(len(loads)), [f"{m:g} kg\n{e['failures']} failed"
                                          for m, e in zip(loads, out["loads"], strict=True)])
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    ax = axes[-1]
    fl = [f for f in out["floors"] if f["plant_c_rr"] is not None
          and f["mu_identified"] is not None]
    if fl:
        c = [f["plant_c_rr"] for f in fl]
        ax.errorbar(c, [f["mu_identified"] for f in fl],
                    yerr=[_num(f["mu_standard_error"]) for f in fl], fmt="o", ms=4)
        lo, hi = 0.9 * min(c), 1.1 * max(c)
        ax.plot([lo, hi], [lo, hi], "k--", lw=0.8)
    ax.set_xlabel("plant C_rr (true) [-]")
    ax.set_ylabel("mu identified [-]")
    ax.grid(alpha=0.3)
    fig.suptitle(f"robustness, held out: {out['seeds']} reporting seeds per load (realistic "
                 "sensors, realistic plant, unknown floor with its identified mu, estimated "
                 "mass, default robot side; red: failed runs, x: never / none)", fontsize=9)
    fig.tight_layout()
    fig.savefig(folder / "robustness.png", dpi=110)
    plt.close(fig)


def headline(out: dict) -> str:
    """One line for the terminal."""
    def f(x, fmt):
        x = _num(x)
        return "n/a" if math.isnan(x) else "inf" if math.isinf(x) else fmt % x

    parts = [f"{e['mass_kg']:g} kg: {e['failures']}/{e['n']} failed, error median "
             f"{f(e['mass_error_rel_median'], '%.3f')} p90 {f(e['mass_error_rel_p90'], '%.3f')}, "
             f"return median {f(e['return_time_s_median'], '%.2f')} s, false triggers "
             f"{f(e['false_triggers_per_10_runs'], '%.1f')}/10 runs"
             for e in out["loads"]]
    return "; ".join(parts) + f"; targets met: {out['all_within_target']}"

