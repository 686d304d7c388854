"""Push recovery: the largest shove on the torso the pushing walk survives.

The Fig. 8 protocol (``fig8_experiment``: realistic sensors, the estimated
mass, 5 kg put on at 7.65 s and compensated from 12.65 s; or the empty cart)
with a horizontal force on the torso for ``SHOVE_DURATION`` (0.1 s) at
``SHOVE_TIME`` (15 s: the compensation has blended in), sagittal from behind
(+x, towards the cart), from the front (−x) and lateral (+y). For each load
and direction the largest force (``RESOLUTION_N`` steps up to ``MAX_FORCE_N``)
after which the robot does not fall within ``AFTER_S`` is found by bisection
(the top force first; a force that is survived is assumed survived for every
smaller one). Each round runs one force per unfinished case on the sweep
engine (:func:`~cartpush_drake.studies.common.pool_map`).

Writes ``push_recovery.json`` (per case ``load_kg``, ``direction``,
``max_force_N``, ``max_impulse_Ns``, ``runs`` and every force tried) and
``push_recovery.png``.
"""

from __future__ import annotations

import dataclasses as dc
from pathlib import Path

import numpy as np

from cartpush_drake.studies.common import pool_map

JSON_NAME = "push_recovery.json"
SCENARIO = "fig8_experiment"
SHOVE_TIME = 15.0  # [s]
SHOVE_DURATION = 0.1  # [s]
AFTER_S = 2.0  # [s] watched after the shove
RESOLUTION_N = 2.0  # [N]
MAX_FORCE_N = 100.0  # [N]
DIRECTIONS = {"+x (from behind)": (1.0, 0.0), "-x (from the front)": (-1.0, 0.0),
              "+y (lateral)": (0.0, 1.0)}
LOADS = (0.0, 5.0)  # [kg]


@dc.dataclass
class ShoveRun:
    """One run: the load [kg], the direction's name, the force [N], short or not."""

    load_kg: float
    direction: str
    force_N: float
    quick: bool = False


def study_scenario(run: ShoveRun):
    """The scenario of one run (``fig8_experiment`` with the run's load and shove;
    quick: no load, the shove at 4 s)."""
    from cartpush_drake.scenario import load_scenario

    s = load_scenario(SCENARIO)
    t_shove = 4.0 if run.quick else SHOVE_TIME
    s.load.mass_kg = run.load_kg
    ux, uy = DIRECTIONS[run.direction]
    s.multibody.shove_time = t_shove
    s.multibody.shove_duration = SHOVE_DURATION
    s.multibody.shove_force = [run.force_N * ux, run.force_N * uy]
    s.duration = t_shove + AFTER_S
    s.name = f"push_{run.load_kg:g}kg_{run.direction.split()[0]}_{run.force_N:g}N"
    s.validate()
    return s


def run_case(run: ShoveRun) -> dict:
    """Simulates one shove; whether it fell and when."""
    from cartpush_drake.simulation import simulate

    m = simulate(study_scenario(run)).metrics
    return {"force_N": run.force_N, "fell": bool(m["fell"]), "fall_time_s": m["fall_time_s"]}


def run(quick: bool = False) -> tuple[dict, dict]:
    """The bisections (quick: the empty cart, sagittal from behind, a 10 N grid)."""
    res = 10.0 if quick else RESOLUTION_N
    forces = res * np.arange(int(round(MAX_FORCE_N / res)) + 1)
    cases = [(m, d) for m in ((0.0,) if quick else LOADS)
             for d in (("+x (from behind)",) if quick else DIRECTIONS)]
    state = {c: {"lo": 0, "hi": None, "tried": []} for c in cases}  # index 0 (no shove) passes
    while True:
        batch = []
        for c, st in state.items():
            if st["hi"] is None and not st["tried"]:
                batch.append((c, len(forces) - 1))
            elif st["hi"] is not None and st["hi"] - st["lo"] > 1:
                batch.append((c, (st["lo"] + st["hi"]) // 2))
        if not batch:
            break
        results = pool_map(run_case, [ShoveRun(c[0], c[1], float(forces[i]), quick)
                                      for c, i in batch], desc="push-recovery")
        for (c, i), r in zip(batch, results, strict=True):
            st = state[c]
            st["tried"].append(r)
            if r["fell"]:
                st["hi"] = i
            else:
                st["lo"] = i
                if st["hi"] is None:  # survived the top force
                    st["hi"] = i + 1
    out_cases = []
    for (m, d), st in state.items():
        top = st["lo"] == len(forces) - 1
        f = float(forces[st["lo"]])
        out_cases.append({"load_kg": m, "direction": d, "max_force_N": f,
                          "max_impulse_Ns": f * SHOVE_DURATION, "at_the_top": top,
                          "runs": len(st["tried"]),
                          "tried": sorted(st["tried"], key=lambda r: r["force_N"])})
    out = {"study": "push-recovery", "quick": quick, "scenario": SCENARIO,
           "settings": {"shove_time_s": 4.0 if quick else SHOVE_TIME,
                        "shove_duration_s": SHOVE_DURATION, "watched_after_s": AFTER_S,
                        "resolution_N": res, "max_force_N": MAX_FORCE_N,
                        "sensors": "realistic (fig8_experiment's)",
                        "mass": "estimated, compensated from 12.65 s",
                        "plant": "the controller's model (no plant: realism)"},
           "cases": out_cases}
    return out, {}


def plot(out: dict, extra: dict, folder: Path) -> None:
    """``push_recovery.png``: the largest survived impulse per direction and load."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.6))
    dirs = list(dict.fromkeys(c["direction"] for c in out["cases"]))
    loads = sorted({c["load_kg"] for c in out["cases"]})
    w = 0.8 / len(loads)
    for k, m in enumerate(loads):
        v = [next((c["max_impulse_Ns"] for c in out["cases"]
                   if c["direction"] == d and c["load_kg"] == m), np.nan) for d in dirs]
        ax.bar(np.arange(len(dirs)) + (k - (len(loads) - 1) / 2) * w, v, w,
               label=f"{m:g} kg on the cart")
    ax.set_xticks(range(len(dirs)), dirs)
    ax.set_ylabel("largest survived impulse [N·s] (0.1 s shove)")
    ax.set_title("push recovery while pushing the cart (realistic sensors, estimated mass)",
                 fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(folder / "push_recovery.png", dpi=110)
    plt.close(fig)


def headline(out: dict) -> str:
    """One line for the terminal."""
    return "; ".join(f"{c['load_kg']:g} kg {c['direction'].split()[0]}: "
                     f"{c['max_force_N']:g} N ({c['max_impulse_Ns']:.1f} N·s"
                     f"{', the top of the range' if c['at_the_top'] else ''})"
                     for c in out["cases"])
