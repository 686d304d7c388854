"""robustness: Monte Carlo over simulated worlds that are not the controller's model.

Each run walks ``diagrams/study_robustness.yaml`` (the Fig. 8 protocol: the
empty cart, a load put on at a step boundary, the estimated mass and the
automatic trigger; realistic sensors; the ``plant:`` realism on) with its own
``random_seed``, which draws the link masses and CoMs of the simulated NAO
and every sensor error. Per load (2, 5 and 8 kg) and run:

* ``mass_error_rel``: (estimate − true) / true, the estimate at the end;
* ``final_offset_mm``: the local ZMP deviation x over the run's last 4 whole
  steps minus its value over the 4 whole steps before the load (the no-load
  value) [mm];
* ``return_time_s``: time from the load until the ZMP is back within 3 mm of
  the no-load value for good (``metrics.event_return_time``);
* ``shift_over_prediction``: the ZMP shift (steps between the load and the
  trigger minus the no-load value) over the hand-height prediction
  −mu·m·z_hand/M_c.

Writes ``robustness.json`` (per load: ``mass_kg``, ``n``, ``falls``, the
medians, 90th percentiles and worst values, each fall with its time and the
state at that time, and the realism settings used) and ``robustness.png``
(each distribution per load).
"""

from __future__ import annotations

import dataclasses as dc
import math
from pathlib import Path

import numpy as np

from cartpush_drake.scenario import load_scenario
from cartpush_drake.simulation import simulate
from cartpush_drake.studies.common import pool_map

#: The JSON file the study writes.
JSON_NAME = "robustness.json"

#: The base scenario.
SCENARIO = "study_robustness.yaml"

#: Loads [kg] and seeds per load of the full study.
LOADS = (2.0, 5.0, 8.0)
SEEDS = 20

#: Targets the study reports against.
TARGET_MASS_REL_P90 = 0.10
TARGET_MASS_REL_MEDIAN = 0.05
TARGET_OFFSET_MM_MEDIAN = 3.0
TARGET_OFFSET_MM_P90 = 5.0


@dc.dataclass
class RobustnessRun:
    """One run: the load [kg], the seed, the short version."""

    load_kg: float
    seed: int
    quick: bool = False


def study_scenario(run: RobustnessRun):
    """The scenario of one run (the study file with the run's load and seed;
    the quick version ends 8 s after the load)."""
    s = load_scenario(SCENARIO)
    s.random_seed = run.seed
    s.load.mass_kg = run.load_kg
    if run.quick:
        s.duration = s.load.time + 8.0
    s.name = f"robustness_{run.load_kg:g}kg_seed{run.seed}"
    s.validate()
    return s


def run_case(run: RobustnessRun) -> dict:
    """Simulates one run and returns its figures (plain types)."""
    s = study_scenario(run)
    m = simulate(s).metrics
    ev = (m.get("events") or [{}])[0]
    no_load = m.get("zmp_offset_x_before_m")
    rec = {"load_kg": run.load_kg, "seed": run.seed, "fell": bool(m["fell"]),
           "fall_time_s": m["fall_time_s"], "trigger_time_s": m["trigger_time_s"],
           "mass_estimate_kg": m["mass_estimate_kg"], "realtime_factor": m["realtime_factor"],
           "warnings": m.get("warnings", [])}
    est = m["mass_estimate_kg"]
    rec["mass_error_rel"] = None if est is None else (est - run.load_kg) / run.load_kg
    final = m["zmp_offset_x_final_m"]
    rec["final_offset_mm"] = (None if m["fell"] or final is None or no_load is None
                              else 1e3 * (final - no_load))
    rec["return_time_s"] = None if m["fell"] else ev.get("return_time_s")
    loaded, pred = m.get("zmp_offset_x_loaded_m"), m.get("predicted_zmp_offset_x_hand_m")
    rec["shift_over_prediction"] = (None if loaded is None or no_load is None or not pred
                                    else (loaded - no_load) / pred)
    if m["fell"]:
        rec["fall"] = {"time_after_load_s": m["fall_time_s"] - s.load.time,
                       "before_trigger": (m["trigger_time_s"] is None
                                          or m["fall_time_s"] < m["trigger_time_s"]),
                       "estimate_kg": est}
    return rec


def _stats(values) -> dict:
    """Median, 90th percentile and worst of the absolute values (None: no values)."""
    v = np.abs(np.asarray([x for x in values if x is not None], dtype=float))
    if not len(v):
        return {"median": None, "p90": None, "worst": None}
    return {"median": float(np.median(v)), "p90": float(np.percentile(v, 90)),
            "worst": float(np.max(v))}


def summarise(load: float, recs: list[dict]) -> dict:
    """One load's entry of ``robustness.json``."""
    err, off = _stats(r["mass_error_rel"] for r in recs), _stats(r["final_offset_mm"] for r in recs)
    ret = [r["return_time_s"] for r in recs if r["return_time_s"] is not None]
    shift = [r["shift_over_prediction"] for r in recs if r["shift_over_prediction"] is not None]
    falls = [r for r in recs if r["fell"]]
    return {
        "mass_kg": load, "n": len(recs), "falls": len(falls),
        "mass_error_rel_median": err["median"], "mass_error_rel_p90": err["p90"],
        "mass_error_rel_worst": err["worst"],
        "final_offset_mm_median": off["median"], "final_offset_mm_p90": off["p90"],
        "final_offset_mm_worst": off["worst"],
        "return_time_s_median": float(np.median(ret)) if ret else None,
        "return_time_s_p90": float(np.percentile(ret, 90)) if ret else None,
        "return_time_s_worst": max(ret) if ret else None,
        "returned": len(ret),
        "shift_over_prediction_median": float(np.median(shift)) if shift else None,
        "fall_details": [{"seed": r["seed"], **r["fall"]} for r in falls],
        "runs": recs,
    }


def run(quick: bool = False, seeds: int | None = None, loads=None) -> tuple[dict, dict]:
    """The study: ``seeds`` seeds (default 20; quick 2) per load of ``loads``
    (default 2, 5, 8 kg; quick 5 kg)."""
    n = seeds or (2 if quick else SEEDS)
    loads = tuple(loads or ((5.0,) if quick else LOADS))
    runs = [RobustnessRun(m, seed=1000 + 100 * i + k, quick=quick)
            for i, m in enumerate(loads) for k in range(n)]
    recs = pool_map(run_case, runs, desc="robustness")
    entries = [summarise(m, [r for r in recs if r["load_kg"] == m]) for m in loads]
    base = load_scenario(SCENARIO)
    targets = {
        "no_falls_at_2_and_5_kg": all(e["falls"] == 0 for e in entries if e["mass_kg"] <= 5),
        "mass_error_p90_within_10pct": all(_le(e["mass_error_rel_p90"], TARGET_MASS_REL_P90)
                                           for e in entries),
        "mass_error_median_within_5pct": all(
            _le(e["mass_error_rel_median"], TARGET_MASS_REL_MEDIAN) for e in entries),
        "final_offset_median_within_3mm": all(
            _le(e["final_offset_mm_median"], TARGET_OFFSET_MM_MEDIAN) for e in entries),
        "final_offset_p90_within_5mm": all(_le(e["final_offset_mm_p90"], TARGET_OFFSET_MM_P90)
                                           for e in entries),
    }
    out = {"study": "robustness", "quick": quick, "scenario": SCENARIO, "seeds": n,
           "definitions": {
               "mass_error_rel": "|estimate - true| / true, the estimate at the end of the run",
               "final_offset_mm": "|ZMP deviation x over the last 4 whole steps - its mean "
                                  "over the 4 whole steps before the load| [mm]",
               "return_time_s": "from the load until the ZMP stays within 3 mm of the "
                                "no-load value",
               "shift_over_prediction": "(ZMP deviation over the steps between the load and "
                                        "the trigger - no-load value) / (-mu m z_hand / M_c)",
               "p90": "90th percentile (numpy linear interpolation)"},
           "realism": {"plant": dc.asdict(base.plant), "sensors": dc.asdict(base.sensors)},
           "loads": entries, "targets": targets, "all_within_target": all(targets.values())}
    return out, {}


def _le(x, limit) -> bool:
    return x is not None and x <= limit


def plot(out: dict, extra: dict, folder: Path) -> None:
    """``robustness.png``: each run's figure per load, with the targets."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = (("mass_error_rel", 100.0, "|mass error| [%]", TARGET_MASS_REL_P90 * 100),
              ("final_offset_mm", 1.0, "|final − no-load ZMP x| [mm]", TARGET_OFFSET_MM_P90),
              ("return_time_s", 1.0, "back within 3 mm after the load [s]", None),
              ("shift_over_prediction", 1.0, "ZMP shift / hand-height prediction [-]", 1.0))
    fig, axes = plt.subplots(1, len(panels), figsize=(4 * len(panels), 3.6))
    loads = [e["mass_kg"] for e in out["loads"]]
    for ax, (key, scale, label, line) in zip(axes, panels, strict=True):
        for i, e in enumerate(out["loads"]):
            v = [abs(r[key]) * scale if key != "shift_over_prediction" else r[key]
                 for r in e["runs"] if r[key] is not None]
            if v:
                ax.boxplot([v], positions=[i], widths=0.5, showfliers=False)
                ax.plot(np.full(len(v), i) + np.linspace(-0.15, 0.15, len(v)), v, ".",
                        alpha=0.6)
            falls = e["falls"]
            if falls:
                ax.annotate(f"{falls} fell", (i, 0), textcoords="offset points",
                            xytext=(0, -14), ha="center", color="C3", fontsize=8)
        if line is not None:
            ax.axhline(line, color="k", lw=0.8, ls="--")
        ax.set_xticks(range(len(loads)), [f"{m:g} kg" for m in loads])
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    fig.suptitle(f"robustness: {out['seeds']} randomised plants per load "
                 "(realistic sensors, plant realism on, estimated mass, automatic trigger)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(folder / "robustness.png", dpi=110)
    plt.close(fig)


def headline(out: dict) -> str:
    """One line for the terminal."""
    def f(x, fmt):
        return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else fmt % x

    parts = [f"{e['mass_kg']:g} kg: error median {f(e['mass_error_rel_median'], '%.3f')} "
             f"p90 {f(e['mass_error_rel_p90'], '%.3f')}, offset median "
             f"{f(e['final_offset_mm_median'], '%.2f')} mm p90 "
             f"{f(e['final_offset_mm_p90'], '%.2f')} mm, falls {e['falls']}/{e['n']}"
             for e in out["loads"]]
    return "; ".join(parts) + f"; targets met: {out['all_within_target']}"
