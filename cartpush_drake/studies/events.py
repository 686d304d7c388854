"""events: loads that come and go, held out: random times, phases and masses.

Run ``k`` is of kind ``KINDS[k mod 8]`` and walks that kind's scenario file
(its walk, floor kind and robot side: realistic sensors, the change detector,
the scheduler re-targeted on every change) with the load schedule drawn from
its ``random_seed``, a reporting seed
(:data:`~cartpush_drake.studies.common.REPORTING_SEEDS`: 6000 + k), on the
realistic plant (``PlantConfig.realistic()``) and an unknown floor, as in the
robustness study: floor ``k mod 10`` (``plant.floor_seed`` 7000 + k mod 10), the
robot's ``robot.mu`` that floor's identification
(:mod:`~cartpush_drake.studies.floors`: known loads on the kind's walk and
floor kind, no compensation, tuning seeds; flat 2 and 4 kg, carpet 1.5 and
3 kg; quick: 4 kg alone). The draws
(uniform; ``T0`` = 7.65 s, the step boundary after the estimator's baseline and
the 4 steps of the no-load offset; one gait cycle is two steps, 1.5 s):

* ``put_on`` (``load_at_3s``, after the baseline): m in [1.5, 6] kg at
  ``T0 + [0, 3)`` s (two gait cycles: every phase);
* ``removed`` (``load_removed``): as ``put_on``, then taken off 6–7.5 s later;
* ``two_loads`` (``two_loads``): m1 in [1.5, 3] kg, then m1 + [1.5, 3] kg in all
  6–7.5 s later;
* ``gradual`` (``gradual``): as ``put_on``, ramped linearly over 1–3 s;
* ``dropped`` (``dropped``): as ``put_on``, a free box dropped from 1–5 cm;
* ``mid_step`` (``mid_step``): as ``put_on`` at 25–75 % of one of the 4 steps
  from ``T0``;
* ``carpet`` (``carpet_4kg``): m in [1.5, 4] kg;
* ``loaded_start`` (``loaded_start``): m in [1.5, 6] kg from t = 0, the
  estimator's empty-cart calibration (:func:`~cartpush_drake.studies.calibrate.calibrate`,
  15 s) walked on the run's floor with a tuning seed (4000 + k), not the run's.

The walk ends 8 s after the last event settles (the loaded start: 12 s).
Per event: the return time (from the event until the local deviation of the
true centre of pressure stays within 3 mm of the no-load value; +inf: never),
the first estimate published after it, when and its error (relative to the
load on the cart after the event; a removal: to the load removed), the run's
false triggers and falls. Targets: return median <= 4 s and p90 <= 5 s, the
first estimate within 20 % in 90 % of the events, no fall. Writes
``events.json`` (+inf as the string ``"inf"``) and ``events.png``.
"""

from __future__ import annotations

import dataclasses as dc
import functools
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from cartpush_drake.studies.common import (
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
JSON_NAME = "events.json"

#: The kinds, in the order the runs cycle through them, with their scenario files.
KIND_FILES = {"put_on": "events/load_at_3s", "removed": "events/load_removed",
              "two_loads": "events/two_loads", "gradual": "events/gradual",
              "dropped": "events/dropped", "mid_step": "events/mid_step",
              "carpet": "events/carpet_4kg", "loaded_start": "events/loaded_start"}
KINDS = tuple(KIND_FILES)
#: The kinds of the quick version (one run each, shorter walks).
QUICK_KINDS = ("put_on", "loaded_start")

#: Runs of the full study.
RUNS = 40
#: Seeds: run ``k`` has ``random_seed = RUN_BASE + k`` (reporting) and, for a
#: loaded start, its calibration ``CALIBRATION_BASE + k`` (tuning).
RUN_BASE = 6000
CALIBRATION_BASE = 4000
#: Identification run ``j`` of floor ``f``: ``random_seed`` 3200 + 10 f + j on
#: the flat walk, 3300 + 10 f + j on the carpet (tuning).
IDENTIFY_BASE = {"flat": 3200, "carpet": 3300}
#: The known loads of the identification per surface [kg] (quick: 4 kg, one run).
IDENTIFY_LOADS = {"flat": (2.0, 4.0), "carpet": (1.5, 3.0)}
IDENTIFY_LOADS_QUICK = {"flat": (4.0,), "carpet": (3.0,)}
#: The scenario file each surface's identification walks.
IDENTIFY_FILES = {"flat": "events/load_at_3s", "carpet": "events/carpet_4kg"}

#: The draws' ranges (see the module doc).
T0 = 7.65  # [s]
T0_QUICK = 5.4  # [s]
MASS_RANGE = (1.5, 6.0)  # [kg]
CARPET_MASS_RANGE = (1.5, 4.0)  # [kg]
FIRST_LOAD_RANGE = (1.5, 3.0)  # [kg] two_loads: the first load
ADDED_RANGE = (1.5, 3.0)  # [kg] two_loads: the second load's addition
GAP_RANGE = (6.0, 7.5)  # [s] from the first to the second event
RAMP_RANGE = (1.0, 3.0)  # [s]
DROP_HEIGHT_RANGE = (0.01, 0.05)  # [m]
AFTER_S = 8.0  # [s] walked after the last event settles
AFTER_S_QUICK = 5.0
CALIBRATION_S = 15.0  # [s]
CALIBRATION_S_QUICK = 6.0

#: Targets.
TARGET_RETURN_MEDIAN_S = 4.0
TARGET_RETURN_P90_S = 5.0
TARGET_FIRST_REL = 0.20
TARGET_FIRST_FRACTION = 0.90


@dc.dataclass
class EventRun:
    """One run of the events study.

    Args:
        index: the run's index ``k``.
        kind: one of :data:`KINDS`.
        seed: the run's ``random_seed`` (a reporting seed).
        events: the drawn schedule, ``{time, mass_kg, ramp, drop, drop_height}`` each.
        duration: the walk's duration [s].
        calibration_seed: the ``random_seed`` of the loaded start's calibration
            walk (a tuning seed; −1: no calibration).
        calibration_duration: that walk's duration [s].
        floor: the floor's index (``plant.floor_seed = FLOOR_SEED_BASE + floor``).
        mu: the robot's ``robot.mu`` [-] (None: the scenario file's).
        realistic: the realistic plant (``PlantConfig.realistic()``) and the
            floor; False: the file's plant (the controller's own model).
        mass_calibration: the robot's ``estimator.mass_calibration`` (its
            floor's identification; empty: none).
    """

    index: int
    kind: str
    seed: int
    events: list[dict]
    duration: float
    calibration_seed: int = -1
    calibration_duration: float = CALIBRATION_S
    floor: int = 0
    mu: float | None = None
    realistic: bool = True
    mass_calibration: list = dc.field(default_factory=list)

    @property
    def surface(self) -> str:
        """The floor kind of the run: "carpet" or "flat"."""
        return "carpet" if self.kind == "carpet" else "flat"


def _u(rng, lo_hi) -> float:
    return float(rng.uniform(*lo_hi))


@functools.cache
def _step_period(kind: str) -> float:
    """The step period of the kind's walk [s]."""
    from cartpush_drake.scenario import load_scenario

    return load_scenario(KIND_FILES[kind]).walk.step_period


def draw_run(index: int, kind: str, quick: bool = False) -> EventRun:
    """The run ``index`` of ``kind``: its schedule drawn from its seed (see the
    module doc; its own random stream)."""
    if kind not in KIND_FILES:
        raise ValueError(f"unknown event kind {kind!r}; one of {', '.join(KINDS)}")
    seed = RUN_BASE + index
    rng = np.random.default_rng([0xE7E, seed])
    t0 = T0_QUICK if quick else T0
    Ts = _step_period(kind)
    t = t0 + float(rng.uniform(0.0, 4.0 * Ts))
    m = _u(rng, CARPET_MASS_RANGE if kind == "carpet" else MASS_RANGE)

    def ev(time, mass, **kw):
        return {"time": round(time, 4), "mass_kg": round(mass, 3), "ramp": 0.0, "drop": False,
                "drop_height": 0.03, **kw}

    if kind == "removed":
        events = [ev(t, m), ev(t + _u(rng, GAP_RANGE), 0.0)]
    elif kind == "two_loads":
        m1 = _u(rng, FIRST_LOAD_RANGE)
        events = [ev(t, m1), ev(t + _u(rng, GAP_RANGE), m1 + _u(rng, ADDED_RANGE))]
    elif kind == "gradual":
        events = [ev(t, m, ramp=round(_u(rng, RAMP_RANGE), 3))]
    elif kind == "dropped":
        events = [ev(t, m, drop=True, drop_height=round(_u(rng, DROP_HEIGHT_RANGE), 4))]
    elif kind == "mid_step":
        j = int(rng.integers(0, 4))
        events = [ev(t0 + Ts * (j + _u(rng, (0.25, 0.75))), m)]
    elif kind == "loaded_start":
        events = [ev(0.0, m)]
    else:  # put_on, carpet
        events = [ev(t, m)]
    last = events[-1]
    after = AFTER_S_QUICK if quick else AFTER_S
    duration = last["time"] + last["ramp"] + after
    cal_seed = -1
    if kind == "loaded_start":
        duration = max(duration, after + 4.0)
        cal_seed = CALIBRATION_BASE + index
    return EventRun(index, kind, seed, events, round(duration, 4), cal_seed,
                    CALIBRATION_S_QUICK if quick else CALIBRATION_S, floor=index % N_FLOORS)


def plan_runs(quick: bool = False, runs: int | None = None) -> list[EventRun]:
    """The study's runs: ``runs`` (default 40; quick: one per :data:`QUICK_KINDS`)
    cycling through the kinds."""
    kinds = QUICK_KINDS if quick else KINDS
    n = runs or (len(QUICK_KINDS) if quick else RUNS)
    if not 1 <= n <= 1000:
        raise ValueError(f"events: runs must be 1..1000, got {n}")
    return [draw_run(k, kinds[k % len(kinds)], quick) for k in range(n)]


def plan_identification(runs: list[EventRun], quick: bool = False,
                        compensated: bool = False) -> list[IdentifyRun]:
    """The identification runs of the (surface, floor) pairs ``runs`` walk on
    (``compensated``: the known load compensated in them)."""
    loads = IDENTIFY_LOADS_QUICK if quick else IDENTIFY_LOADS
    pairs = sorted({(r.surface, r.floor) for r in runs if r.realistic})
    return [IdentifyRun(f, m, IDENTIFY_BASE[surf] + 10 * f + j, quick=quick,
                        scenario=IDENTIFY_FILES[surf], realistic=True, surface=surf,
                        compensate=compensated)
            for surf, f in pairs for j, m in enumerate(loads[surf])]


def run_scenario(run: EventRun, calibration_file: str = ""):
    """The scenario of a run: its kind's file with the drawn schedule, seed,
    duration and (loaded start) ``calibration_file``."""
    from cartpush_drake.loads import LoadEvent
    from cartpush_drake.realism import PlantConfig
    from cartpush_drake.scenario import load_scenario, resolve_robot

    s = load_scenario(KIND_FILES[run.kind])
    s.random_seed = run.seed
    s.load.events = [LoadEvent(**e) for e in run.events]
    s.duration = run.duration
    s.estimator.calibration_file = calibration_file
    if run.realistic:
        s.plant = PlantConfig.realistic()
        place_on_floor(s, FLOOR_SEED_BASE + run.floor)  # and that floor's robot
    if run.mu is not None:
        s.robot.mu = run.mu
    if run.mass_calibration:
        s.estimator.mass_calibration = [list(p) for p in run.mass_calibration]
    s.name = f"events_{run.kind}_{run.index}"
    s = resolve_robot(s)
    s.validate()
    return s


def phases(s, t: float) -> tuple[float | None, float | None]:
    """``(phase in the step, phase in the gait cycle)`` of time ``t`` (0..1),
    from the first step boundary of the plan (None before it: a loaded start)."""
    first = s.walk.initial_stand + s.walk.double_support
    if t < first:
        return None, None
    x = (t - first) / s.walk.step_period
    return float(x % 1.0), float((x / 2.0) % 1.0)


def run_case(run: EventRun) -> dict:
    """Simulates one run (after its calibration walk, for a loaded start) and
    returns its figures per event (plain types)."""
    from cartpush_drake.simulation import simulate
    from cartpush_drake.studies.calibrate import calibrate, write_calibration

    cal_info, cal_path = None, ""
    if run.calibration_seed >= 0:
        cal = calibrate(run_scenario(run), duration=run.calibration_duration,
                        seed=run.calibration_seed)
        fd, cal_path = tempfile.mkstemp(prefix="cartpush_events_cal_", suffix=".json")
        os.close(fd)
        write_calibration(cal, cal_path)
        cal_info = {"seed": cal.random_seed, "duration_s": run.calibration_duration,
                    "baseline_force_N": cal.baseline_force_N,
                    "baseline_acc_mps2": cal.baseline_acc_mps2,
                    "zmp_offset_x_m": cal.zmp_offset_x_m,
                    "friction_coefficient": cal.friction_coefficient, "steps": cal.steps}
    try:
        s = run_scenario(run, cal_path)
        m = simulate(s).metrics
    finally:
        if cal_path:
            os.unlink(cal_path)
    rec = {"index": run.index, "kind": run.kind, "seed": run.seed, "scenario": KIND_FILES[run.kind],
           "schedule": run.events, "duration_s": run.duration, "calibration": cal_info,
           "realistic_plant": run.realistic, "floor": run.floor,
           "floor_seed": FLOOR_SEED_BASE + run.floor if run.realistic else None,
           "mu_robot": s.robot.mu,
           "mass_calibration": [list(p) for p in s.estimator.mass_calibration],
           "plant_c_rr": m.get("plant_c_rr"),
           "fell": bool(m["fell"]), "fall_time_s": m["fall_time_s"],
           "success": m.get("success"), "cop_margin_min_m": m.get("cop_margin_min_m"),
           "cop_outside_longest_s": m.get("cop_outside_longest_s"),
           "cop_edge_longest_s": m.get("cop_edge_longest_s"),
           "false_triggers": int(m.get("false_triggers") or 0),
           "false_trigger_times_s": m.get("false_trigger_times_s", []),
           "estimate_valid": m.get("estimate_valid"), "warnings": m.get("warnings", []),
           "realtime_factor": m["realtime_factor"]}
    events, prev = [], 0.0
    for e in m.get("events") or []:
        true = e["mass_kg"]
        ref = true if true > 0 else prev
        first = e.get("first_estimate_kg")
        t_first = e.get("first_estimate_time_s")
        step_phase, cycle_phase = phases(s, e["time_s"])
        events.append({
            "time_s": e["time_s"], "mass_kg": true, "previous_mass_kg": prev,
            "step_phase": step_phase, "cycle_phase": cycle_phase,
            "estimate_kg": e.get("estimate_kg"), "first_estimate_kg": first,
            "first_estimate_time_s": t_first,
            "first_estimate_delay_s": None if t_first is None else t_first - e["time_s"],
            "first_estimate_error_rel": (None if first is None or ref <= 0
                                         else (first - true) / ref),
            "error_reference_kg": ref,
            "detection_time_s": e.get("detection_time_s"),
            "trigger_time_s": e.get("trigger_time_s"),
            "return_time_s": e.get("return_time_s"),
            "robot_view_return_time_s": e.get("robot_view_return_time_s"),
            "deviation_peak_m": e.get("deviation_peak_m"),
            "deviation_p95_m": e.get("deviation_p95_m")})
        prev = true
    rec["events"] = events
    return rec


def _inf(x) -> float:
    return math.inf if x is None else float(x)


def summarise(recs: list[dict]) -> dict:
    """The statistics over the events of ``recs`` (failures as +inf: a return
    that never comes, a first estimate that is missing)."""
    evs = [(r, e) for r in recs for e in r["events"]]
    ret = [_inf(e["return_time_s"]) for _, e in evs]
    err = [_inf(None if e["first_estimate_error_rel"] is None
                else abs(e["first_estimate_error_rel"])) for _, e in evs]
    delay = [_inf(e["first_estimate_delay_s"]) for _, e in evs]
    within = [x <= TARGET_FIRST_REL for x in err]
    n_runs = len(recs)
    ft = sum(r["false_triggers"] for r in recs)
    return {
        "runs": n_runs, "events": len(evs),
        "return_time_s_median": quantile(ret, 0.5), "return_time_s_p90": quantile(ret, 0.9),
        "return_time_s_worst": max(ret) if ret else None,
        "never_returned": [f"{r['kind']}#{r['index']}@{e['time_s']:g}s" for r, e in evs
                           if e["return_time_s"] is None],
        "first_estimate_error_rel_median": quantile(err, 0.5),
        "first_estimate_error_rel_p90": quantile(err, 0.9),
        "first_estimate_within_20pct_fraction": (sum(within) / len(within)) if within else None,
        "first_estimate_delay_s_median": quantile(delay, 0.5),
        "first_estimate_delay_s_p90": quantile(delay, 0.9),
        "false_triggers": ft,
        "false_triggers_per_10_runs": 10.0 * ft / n_runs if n_runs else None,
        "false_trigger_runs": [{"seed": r["seed"], "kind": r["kind"],
                                "times_s": r["false_trigger_times_s"]}
                               for r in recs if r["false_triggers"]],
        "falls": [{"seed": r["seed"], "kind": r["kind"], "fall_time_s": r["fall_time_s"]}
                  for r in recs if r["fell"]],
    }


def targets(summary: dict) -> dict:
    """The study's targets from its overall :func:`summarise`."""
    def le(x, limit):
        return x is not None and x <= limit

    frac = summary["first_estimate_within_20pct_fraction"]
    return {"return_median_within_4s": le(summary["return_time_s_median"],
                                          TARGET_RETURN_MEDIAN_S),
            "return_p90_within_5s": le(summary["return_time_s_p90"], TARGET_RETURN_P90_S),
            "first_estimate_within_20pct_in_90pct": frac is not None
            and frac >= TARGET_FIRST_FRACTION,
            "no_fall": not summary["falls"]}


def run(quick: bool = False, seeds: int | None = None, realistic: bool = True,
        identify_compensated: bool = True, calibrate_mass: bool = True) -> tuple[dict, dict]:
    """The study: ``seeds`` runs (default 40; quick: 2 short runs), on the
    realistic plant and the unknown floors with their identified mu
    (``realistic=False``: the scenario files' plant and mu;
    ``identify_compensated``: the identification runs compensate their known
    load); ``calibrate_mass``: the robot's ``estimator.mass_calibration`` is
    its floor's too (``floors.refined_floor``)."""
    runs = plan_runs(quick, seeds)
    for r in runs:
        r.realistic = realistic
    ident = plan_identification(runs, quick, identify_compensated)
    with shared_engine():
        floors = identify_refined(ident, pool_map, "events")
        for r in runs:
            if r.realistic:
                r.mu = floors[(r.surface, r.floor)]["mu_identified"]
                if calibrate_mass:
                    r.mass_calibration = floors[(r.surface, r.floor)].get(
                        "mass_calibration") or []
        recs = pool_map(run_case, runs, desc="events")
    summary = summarise(recs)
    tg = targets(summary)
    out = {"study": "events", "quick": quick, "n_runs": len(runs),
           "realistic_plant": realistic, "identify_compensated": identify_compensated,
           "calibrate_mass": calibrate_mass,
           "identify_refined": True,
           "seed_split": seed_split([r.calibration_seed for r in runs if r.calibration_seed >= 0]
                                    + [r.seed for r in ident]
                                    + [r.seed + REFINE_SEED_OFFSET for r in ident],
                                    [r.seed for r in runs]),
           "floors": list(floors.values()),
           "kinds": {k: KIND_FILES[k] for k in dict.fromkeys(r.kind for r in runs)},
           "ranges": {"t0_s": T0_QUICK if quick else T0, "mass_kg": list(MASS_RANGE),
                      "carpet_mass_kg": list(CARPET_MASS_RANGE),
                      "two_loads_first_kg": list(FIRST_LOAD_RANGE),
                      "two_loads_added_kg": list(ADDED_RANGE), "gap_s": list(GAP_RANGE),
                      "ramp_s": list(RAMP_RANGE), "drop_height_m": list(DROP_HEIGHT_RANGE),
                      "after_s": AFTER_S_QUICK if quick else AFTER_S,
                      "calibration_s": CALIBRATION_S_QUICK if quick else CALIBRATION_S},
           "definitions": {
               "return_time_s": "from the event until the local deviation of the true CoP "
                                "stays within 3 mm of the no-load value, up to the next "
                                "event (+inf: never)",
               "first_estimate_error_rel": "(first estimate published after the event - the "
                                           "load after it) / that load; a removal: / the "
                                           "load removed (+inf: no estimate)",
               "p90": "90th percentile (linear interpolation; inf when it falls on or next "
                      "to an infinite entry)",
               "inf": "+inf is written as the string \"inf\" (JSON has no infinity)"},
           "summary": summary,
           "by_kind": {k: summarise([r for r in recs if r["kind"] == k])
                       for k in dict.fromkeys(r.kind for r in runs)},
           "targets": tg, "all_within_target": all(tg.values()), "runs": recs}
    return json_infs(out), {}


def _num(x) -> float:
    if x == "inf":
        return math.inf
    return math.nan if x is None else float(x)


def plot(out: dict, extra: dict, folder: Path) -> None:
    """``events.png``: per kind, each event's return time, first-estimate
    error and delay (x at the top edge: never / none), with the targets."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinds = list(out["kinds"])
    panels = (("return_time_s", 1.0, "ZMP back after the event [s]", TARGET_RETURN_P90_S),
              ("first_estimate_error_rel", 100.0, "first estimate error [%]",
               TARGET_FIRST_REL * 100),
              ("first_estimate_delay_s", 1.0, "first estimate after the event [s]", None))
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 4.0))
    for ax, (key, scale, label, line) in zip(axes, panels, strict=True):
        pts = [(kinds.index(r["kind"]), _num(e[key]) * scale, r["fell"])
               for r in out["runs"] for e in r["events"]]
        finite = [abs(v) for _, v, _ in pts if math.isfinite(v)]
        top = 1.15 * max(finite + [line or 0.0, 1e-3])
        total = {i: sum(p[0] == i for p in pts) for i, _, _ in pts}
        count: dict = {}
        for i, v, fell in pts:
            v = math.inf if math.isnan(v) else v  # none: drawn as never
            j = count[i] = count.get(i, -1) + 1
            x = i + (0.3 * (j / (total[i] - 1) - 0.5) if total[i] > 1 else 0.0)
            ax.plot(x, v if math.isfinite(v) else top,  # never: at the top edge
                    "x" if not math.isfinite(v) else ".", color="C3" if fell else "C0",
                    alpha=0.7)
        ax.set_xlim(-0.6, len(kinds) - 0.4)
        if line is not None:
            ax.axhline(line, color="k", lw=0.8, ls="--")
            if key == "first_estimate_error_rel":
                ax.axhline(-line, color="k", lw=0.8, ls="--")
        ax.set_ylim(-1.1 * top if key == "first_estimate_error_rel" else 0.0, 1.1 * top)
        ax.set_xticks(range(len(kinds)), kinds, rotation=30, ha="center", fontsize=8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    s = out["summary"]
    plant = ("realistic plant, unknown floor with its identified mu" if out["realistic_plant"]
             else "the scenario files' plant and mu")
    fig.suptitle(f"events, held out: {out['n_runs']} runs, {s['events']} events on reporting "
                 f"seeds (realistic sensors, {plant}, estimated mass, default robot side; red: "
                 "the run fell; x: never / none)", fontsize=9)
    fig.tight_layout()
    fig.savefig(folder / "events.png", dpi=110)
    plt.close(fig)


def headline(out: dict) -> str:
    """One line for the terminal."""
    s = out["summary"]

    def f(x, fmt):
        x = _num(x)
        return "n/a" if math.isnan(x) else "inf" if math.isinf(x) else fmt % x

    return (f"{s['events']} events in {s['runs']} runs: return median "
            f"{f(s['return_time_s_median'], '%.2f')} s p90 {f(s['return_time_s_p90'], '%.2f')} s, "
            f"first estimate within 20 % in {f(s['first_estimate_within_20pct_fraction'], '%.2f')}"
            f" of the events, false triggers {s['false_triggers']}, falls {len(s['falls'])}; "
            f"targets met: {out['all_within_target']}")
