"""The load-accuracy study: loads 0–8 kg on the flat and the carpet floor.

Multibody walks with the default sensor errors (``diagrams/study_mass_accuracy.yaml``),
and on flat ground again with random ±10 % FSR gain errors. Every run carries
several observer designs on the same measured signals (one simulation per
load), so the gain of each design choice is visible:

- ``default``: the project's observer, hand-height lever arm, in-air FSR tare,
  empty-cart baseline (zero-load calibration);
- ``no_tare``: the same on the untared FSRs (a second ``KinematicCom``);
- ``paper_zc``: the paper's form, lever arm and CoM height Z_c, tared, with
  the baseline;
- ``uncalibrated``: hand height and tare but no empty-cart baseline: the load
  is the absolute window force over ``mu g`` minus the cart's own mass;
- ``fsr_weight``: the default with the measured vertical load (the tared FSR
  sum N) in place of M g, ``F = [N (c − p) − M c_z c̈]/z_h``, from the logged
  observer inputs (the FSRs sample once per tick and miss the foot-impact
  peaks, so their window-mean sum differs from the weight).

It also measures the Kalman estimate's response time to the load step
(:mod:`cartpush_drake.studies.common`). Writes ``mass_accuracy.json``,
``mass_accuracy.png`` (estimate against truth with the paper's ±20 % band) and
``kalman_response.png``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from cartpush_drake.studies.common import (
    PAPER_BAND,
    TARGET_GAIN_REL,
    TARGET_KF_T90,
    TARGET_MASS_ABS,
    TARGET_MASS_REL,
    VARIANTS,
    StudyRun,
    pool_map,
    run_mass_case,
)


def _limit(m: float, rel: float) -> float:
    return max(rel * m, TARGET_MASS_ABS)


#: The JSON file the study writes.
JSON_NAME = "mass_accuracy.json"


def run(quick: bool = False) -> tuple[dict, dict]:
    """The load-accuracy study (module doc); returns (JSON dict, plot data)."""
    f = "study_mass_accuracy.yaml"
    if quick:
        loads_flat, loads_carpet, loads_gain = [0.0, 5.0], [], [5.0]
    else:
        loads_flat = [float(m) for m in range(0, 9)]
        loads_carpet = loads_flat
        loads_gain = [float(m) for m in range(2, 9)]
    runs = ([StudyRun(f"flat_{m:g}kg", f, m, "flat", seed=int(10 + m), quick=quick)
             for m in loads_flat]
            + [StudyRun(f"carpet_{m:g}kg", f, m, "carpet", seed=int(30 + m), quick=quick)
               for m in loads_carpet]
            + [StudyRun(f"flat_{m:g}kg_gain10", f, m, "flat", seed=int(50 + m),
                        gain_error_range=0.10, quick=quick) for m in loads_gain])
    results = pool_map(run_mass_case, runs, desc="mass-accuracy")
    recs = [r for r, _ in results]
    traces = {r["label"]: d for r, d in results}

    def rows(floor, gain):
        return [r for r in recs if r["floor"] == floor
                and (r["gain_error_range"] > 0) == gain]

    lo = 2.0
    flat = [r for r in rows("flat", False) if r["mass_true_kg"] >= lo]
    gain = [r for r in rows("flat", True) if r["mass_true_kg"] >= lo]

    def ok(r, rel):
        return r["valid"] and abs(r["error_kg"]) <= _limit(r["mass_true_kg"], rel)

    def worst(rs, key="default"):
        vals = [abs(r["variants"][key]["relative_error"]) for r in rs
                if r["valid"] and key in r["variants"]]
        return max(vals) if vals else None

    t90 = [r["kalman"]["t90_s"] for r in flat if r["valid"] and "kalman" in r]
    summary = {
        "flat_default_max_abs_relative_error": worst(flat),
        "flat_default_all_within_target": bool(flat) and all(ok(r, TARGET_MASS_REL)
                                                              for r in flat),
        "flat_gain10_max_abs_relative_error": worst(gain),
        "flat_gain10_all_within_target": bool(gain) and all(ok(r, TARGET_GAIN_REL)
                                                            for r in gain),
        "kalman_t90_s_max": max(t90) if t90 else None,
        "kalman_t90_s_median": float(np.median(t90)) if t90 else None,
        "kalman_t90_within_target": bool(t90) and max(t90) <= TARGET_KF_T90,
        "per_variant_max_abs_relative_error_flat": {v: worst(flat, v) for v in VARIANTS},
        "per_variant_mean_relative_error_flat": {
            v: float(np.mean([r["variants"][v]["relative_error"] for r in flat
                              if r["valid"] and v in r["variants"]]))
            if any(r["valid"] and v in r["variants"] for r in flat) else None
            for v in VARIANTS},
        "falls": [r["label"] for r in recs if r["fell"]],
        "invalid": [r["label"] for r in recs if not r["valid"]],
    }
    out = {
        "study": "mass-accuracy", "quick": quick,
        "scenario": f,
        "definitions": {
            "estimate": "(F_after - F_before)/(mu g), window means of "
                        "force_raw x over whole steps; uncalibrated: "
                        "F_after/(mu g) - m_cart (m_cart the cart's own mass)",
            "windows": "before: the window_steps whole steps ending at the load; "
                       "after: window_steps whole steps from the first step boundary "
                       "settle s after the load",
            "t90": "time from the load until the centred one-step (0.75 s) moving "
                   "mean of the Kalman force_estimate reaches F0 + 0.9 (F1 - F0), "
                   "F0/F1 the before/after window means of the estimate",
            "targets": {"default_rel": TARGET_MASS_REL, "default_abs_kg": TARGET_MASS_ABS,
                        "gain10_rel": TARGET_GAIN_REL, "kalman_t90_s": TARGET_KF_T90,
                        "loads_kg": "2-8, flat"},
        },
        "summary": summary,
        "runs": recs,
    }
    return out, {"traces": traces}


def plot(out: dict, extra: dict, folder: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    recs = [r for r in out["runs"] if r["valid"]]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    mx = 8.5
    for ax, floor in zip(axes, ("flat", "carpet"), strict=True):
        xs = np.linspace(0, mx, 10)
        ax.fill_between(xs, xs * (1 - PAPER_BAND), xs * (1 + PAPER_BAND), color="0.88",
                        label="paper ±20 %")
        ax.plot(xs, xs, "k-", lw=0.8)
        styles = {"default": ("o", "tab:blue"), "no_tare": ("^", "tab:orange"),
                  "fsr_weight": ("v", "tab:cyan"),
                  "paper_zc": ("s", "tab:green"), "uncalibrated": ("x", "tab:red")}
        for v, (mk, col) in styles.items():
            pts = [(r["mass_true_kg"], r["variants"][v]["mass_estimate_kg"])
                   for r in recs if r["floor"] == floor and r["gain_error_range"] == 0
                   and v in r["variants"]]
            if pts:
                p = np.array(pts)
                ax.plot(p[:, 0], p[:, 1], mk, color=col, label=v, ms=6, mfc="none"
                        if v != "default" else col)
        if floor == "flat":
            pts = [(r["mass_true_kg"], r["mass_estimate_kg"]) for r in recs
                   if r["floor"] == "flat" and r["gain_error_range"] > 0]
            if pts:
                p = np.array(pts)
                ax.plot(p[:, 0], p[:, 1], "D", color="tab:purple", ms=5,
                        label="default, ±10 % FSR gains")
        fell = [r["mass_true_kg"] for r in out["runs"] if r["floor"] == floor
                and not r["valid"]]
        for m in fell:
            ax.axvline(m, color="tab:red", ls=":", lw=0.8)
        ax.set_xlim(0, mx)
        ax.set_ylim(-0.5, mx + 1.5)
        ax.set_xlabel("true load [kg]")
        ax.set_ylabel("estimated load [kg]")
        mu = {"flat": 0.07, "carpet": 0.15}[floor]
        ax.set_title(f"{floor} floor (mu = {mu:g})" + (", dotted: fell" if fell else ""))
        ax.legend(fontsize=8, loc="upper left")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(folder / "mass_accuracy.png", dpi=110)
    plt.close(fig)

    traces = extra.get("traces", {})
    by_label = {r["label"]: r for r in out["runs"]}
    fig, ax = plt.subplots(figsize=(8, 4))
    shown = 0
    for label, d in traces.items():
        r = by_label.get(label)
        if (r is None or not r.get("valid") or "kalman" not in r or r["floor"] != "flat"
                or r["gain_error_range"] > 0 or r["mass_true_kg"] not in (2.0, 5.0, 8.0)):
            continue
        k = r["kalman"]
        t_load = r["windows_s"]["before"][1]
        m = (d["t"] > t_load - 1.5) & (d["t"] < t_load + 3.0)
        line, = ax.plot(d["t"][m] - t_load, d["kalman"][m], lw=1.2,
                        label=f"Kalman, {r['mass_true_kg']:g} kg (t90 {k['t90_s']:.2f} s)")
        ax.plot(d["t"][m] - t_load, d["push_true"][m], lw=0.5, color=line.get_color(),
                alpha=0.45)
        level = k["force_before_N"] + 0.9 * (k["force_after_N"] - k["force_before_N"])
        ax.hlines(level, 0, 3.0, colors=line.get_color(), linestyles=":", lw=0.8)
        t90 = k["t90_s"]
        if t90 is not None and math.isfinite(t90):
            ax.plot(t90, level, "v", color=line.get_color())
        shown += 1
    ax.axvline(0.0, color="k", ls="--", lw=0.8, label="load on")
    ax.set_xlabel("time from the load [s]")
    ax.set_ylabel("push x [N]")
    ax.set_title("Kalman force estimate at the load step (thin: true push; "
                 "dotted: 90 % level)", fontsize=10)
    if shown:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(folder / "kalman_response.png", dpi=110)
    plt.close(fig)
