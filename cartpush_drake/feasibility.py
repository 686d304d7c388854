"""The feasibility map: the largest load the robot pushes safely, by floor, slope and step.

For each cell (the floor's rolling coefficient C_rr, a uniform incline θ
under robot and cart, the step length) the largest load, at
``resolution_kg`` up to ``max_load_kg``, for which the base scenario
(``diagrams/feasibility.yaml``: a 20 s push, the load put on at 7.65 s,
realistic sensors, the estimated mass, the change trigger) neither falls nor
lets the measured ZMP come closer than ``margin_m`` to the edge of the
support polygon (the metric ``zmp_margin_min_m``). The load is found by
bisection over the resolution grid: the top load is tried first, then the
grid is halved between the largest load that passed and the smallest that
failed (a load that passes is assumed to pass for every lighter one). Every
round runs one load per unfinished cell, all cells at once, through the sweep
engine (:func:`cartpush_drake.sweep.run_scenarios`, Dask), so the map scales
with the workers and a run finished before is not run again.

The controller's and the estimator's mu are the cell's C_rr (a known floor).

The analytic prediction (:func:`predicted_max_load`) is the load whose push,
before the compensation acts, moves the ZMP to ``margin_m`` from the sole's
edge: the push of load m on the incline is m g (mu cos θ + sin θ), it moves
the ZMP by that times z_h / (M g cos θ) (the hand height z_h, the robot's mass
M), backwards to the heel when it is positive, forwards to the toe when the
cart pulls (downhill, sin θ > mu cos θ); the room is the distance of the
planned ZMP (the ankle plus ``walk.zmp_forward_offset``) to that edge.

:func:`max_load` interpolates a written ``feasibility.json``.
"""

from __future__ import annotations

import dataclasses as dc
import json
import math
import time
from pathlib import Path

import numpy as np

from cartpush_drake.robots.nao import SOLE_HEEL_X, SOLE_TOE_X

#: The feasibility table bundled with the package (the full grid).
DEFAULT_TABLE = "feasibility.json"
JSON_NAME = "feasibility.json"
BASE_SCENARIO = "feasibility"


@dc.dataclass
class FeasibilityConfig:
    """The grid and the criterion of the map.

    Args:
        c_rr: the floors' rolling coefficients [-].
        slopes_deg: the inclines, positive uphill [deg].
        step_lengths_m: the step lengths [m].
        resolution_kg: the load grid [kg].
        max_load_kg: the largest load tried [kg].
        margin_m: the smallest ZMP margin inside the support polygon [m].
        duration: each run's length [s].
        base: the base scenario (a bundled name or a path).
    """

    c_rr: tuple = (0.03, 0.07, 0.15)
    slopes_deg: tuple = (-5.0, -2.5, 0.0, 2.5, 5.0)
    step_lengths_m: tuple = (0.02, 0.03, 0.04)
    resolution_kg: float = 0.25  # [kg]
    max_load_kg: float = 12.0  # [kg]
    margin_m: float = 0.005  # [m]
    duration: float = 20.0  # [s]
    base: str = BASE_SCENARIO

    @classmethod
    def quick(cls) -> FeasibilityConfig:
        """The 2 × 2 corner map (lightest and heaviest floor, steepest down and
        uphill) at the middle step length, on a 1 kg grid."""
        return cls(c_rr=(0.03, 0.15), slopes_deg=(-5.0, 5.0), step_lengths_m=(0.03,),
                   resolution_kg=1.0)

    def loads(self) -> np.ndarray:
        """The load grid, 0 to ``max_load_kg`` [kg]."""
        n = int(round(self.max_load_kg / self.resolution_kg))
        return self.resolution_kg * np.arange(n + 1)

    def cells(self) -> list[tuple[float, float, float]]:
        return [(c, s, h) for h in self.step_lengths_m for c in self.c_rr
                for s in self.slopes_deg]


def cell_overrides(c_rr: float, slope_deg: float, step_length: float, load: float) -> dict:
    """The scenario overrides of one run of a cell."""
    return {"floor.rolling_coefficient": c_rr, "floor.slope_deg": slope_deg,
            "robot.mu": c_rr,
            "walk.step_length": step_length, "load.mass_kg": float(load)}


def passed(row: dict, margin_m: float) -> bool:
    """Whether a run is safe: it did not fall or fail, and its smallest ZMP
    margin is at least ``margin_m``."""
    m = row.get("zmp_margin_min_m")
    return row.get("status") == "ok" and m is not None and m >= margin_m


@dc.dataclass
class _Cell:
    c_rr: float
    slope_deg: float
    step_length_m: float
    lo: int = -1  # the largest grid index known to pass
    hi: int = -1  # the smallest grid index known to fail (-1: none yet)
    tried: list = dc.field(default_factory=list)
    top_done: bool = False

    def next_index(self, n: int) -> int | None:
        if not self.top_done:
            return n - 1
        if self.hi < 0 or self.hi - self.lo <= 1:
            return None
        return (self.lo + self.hi) // 2


def predicted_max_load(c_rr: float, slope_deg: float, *, hand_height: float,
                       robot_mass: float, zmp_forward_offset: float, margin_m: float,
                       cart_mass: float = 0.0) -> float:
    """The analytic largest load [kg] (see the module doc); ``inf`` when the
    push vanishes. ``cart_mass`` [kg]: the cart's own mass, when its push is
    not compensated either."""
    th = math.radians(slope_deg)
    k = c_rr * math.cos(th) + math.sin(th)
    room = (zmp_forward_offset - SOLE_HEEL_X if k > 0 else SOLE_TOE_X - zmp_forward_offset)
    room -= margin_m
    if abs(k) < 1e-12:
        return math.inf
    return max(robot_mass * math.cos(th) * room / (hand_height * abs(k)) - cart_mass, 0.0)


def run(out_dir: str | Path, config: FeasibilityConfig | None = None, *,
        workers: int | None = None, scheduler: str | None = None,
        progress: bool = True, client=None, simulate_fn=None) -> dict:
    """Computes the map into ``out_dir`` (``runs/``, ``results.parquet`` of
    every run, ``feasibility.json``, one heat map per step length); returns the
    ``feasibility.json`` content. Runs finished in ``out_dir`` before are reused.

    Args:
        out_dir: the map's folder (a sweep folder: continued, never replaced).
        config: the grid and the criterion (default: the full map).
        workers, scheduler: a local cluster's size, or a running scheduler
            (see :func:`cartpush_drake.sweep.sweep_client`).
        progress: a progress bar per bisection round.
        client: a Dask client to use instead of starting one.
        simulate_fn: what each task runs instead of ``simulate`` (tests).
    """
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.sweep import apply_overrides, run_scenarios, sweep_client
    from cartpush_drake.sweep.engine import SWEEP_MARKER

    config = config or FeasibilityConfig()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / SWEEP_MARKER).write_text("a feasibility map of cartpush-drake (a sweep folder): "
                                    "continued, never replaced, by the next run into it\n")
    base = load_scenario(config.base)
    base.duration = config.duration
    loads = config.loads()
    cells = [_Cell(*c) for c in config.cells()]
    t0 = time.perf_counter()
    n_runs = 0
    import contextlib

    own = contextlib.nullcontext(client) if client is not None \
        else sweep_client(workers, scheduler)
    with own as client:
        n_workers = len(client.scheduler_info().get("workers", {}))
        while True:
            batch = []
            for cell in cells:
                i = cell.next_index(len(loads))
                if i is not None:
                    ov = cell_overrides(cell.c_rr, cell.slope_deg, cell.step_length_m, loads[i])
                    batch.append((cell, i, ov, apply_overrides(base, ov)))
            if not batch:
                break
            res = run_scenarios([(ov, s) for _, _, ov, s in batch], out, client=client,
                                plots=False, progress=progress, simulate_fn=simulate_fn)
            n_runs += res.executed
            for (cell, i, _, _), row in zip(batch, res.rows, strict=True):
                ok = passed(row, config.margin_m)
                cell.tried.append({"load_kg": float(loads[i]), "passed": ok,
                                   "status": row.get("status"),
                                   "margin_mm": _mm(row.get("zmp_margin_min_m")),
                                   "mass_estimate_kg": row.get("mass_estimate_kg"),
                                   "hand_height_m": row.get("hand_height_m")})
                if not cell.top_done:
                    cell.top_done = True
                    if ok:
                        cell.lo = i
                    else:
                        cell.hi = i
                elif ok:
                    cell.lo = i
                else:
                    cell.hi = i
    wall = time.perf_counter() - t0
    table = _table(config, base, cells, loads, wall, n_workers, n_runs)
    from cartpush_drake.reporting.outputs import dumps

    tmp = out / f".{JSON_NAME}.tmp"
    tmp.write_text(dumps(table))
    tmp.replace(out / JSON_NAME)
    plot(table, out)
    return table


def _mm(x):
    return None if x is None else 1e3 * float(x)


def _table(config, base, cells, loads, wall, n_workers, n_runs) -> dict:
    m_c = base.cart.own_mass
    entries = []
    for c in cells:
        best = next((t for t in c.tried if t["load_kg"] == loads[c.lo]), None) \
            if c.lo >= 0 else None
        heights = [t["hand_height_m"] for t in c.tried if t["hand_height_m"] is not None]
        z_h = float(np.mean(heights)) if heights else None
        pred = None if z_h is None else predicted_max_load(
            c.c_rr, c.slope_deg, hand_height=z_h, robot_mass=base.preview.robot_mass,
            zmp_forward_offset=base.walk.zmp_forward_offset, margin_m=config.margin_m,
            cart_mass=m_c)
        entries.append({
            "c_rr": c.c_rr, "slope_deg": c.slope_deg, "step_length_m": c.step_length_m,
            "max_load_kg": float(loads[c.lo]) if c.lo >= 0 else None,
            "margin_mm": best["margin_mm"] if best else None,
            "runs": len(c.tried), "capped": c.lo == len(loads) - 1,
            "predicted_max_load_kg": None if pred is None else min(pred, config.max_load_kg),
            "hand_height_m": z_h,
            "tried": sorted(c.tried, key=lambda t: t["load_kg"]),
        })
    return {
        "cells": entries,
        "settings": {**{k: (list(v) if isinstance(v, tuple) else v)
                        for k, v in dc.asdict(config).items()},
                     "criterion": "no fall and zmp_margin_min_m >= margin_m",
                     "mu": "the cell's C_rr, for the controller and the estimator",
                     "sensors": "realistic (the base scenario's)",
                     "mass": "estimated (change trigger)",
                     "prediction": {"hand_height_m": "the cell's runs' mean hand height",
                                    "robot_mass_kg": base.preview.robot_mass,
                                    "zmp_forward_offset_m": base.walk.zmp_forward_offset,
                                    "cart_mass_kg": m_c}},
        "wall_time_s": wall, "workers": n_workers, "runs_executed": n_runs,
        "runs_total": sum(len(c.tried) for c in cells),
    }


def plot(table: dict, folder: Path) -> list[Path]:
    """One heat map per step length (floor × slope), the prediction written in
    each cell beside the measured load."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cells = table["cells"]
    c_rr = sorted({c["c_rr"] for c in cells})
    slopes = sorted({c["slope_deg"] for c in cells})
    paths = []
    cap = table["settings"]["max_load_kg"]
    for h in sorted({c["step_length_m"] for c in cells}):
        grid = np.full((len(c_rr), len(slopes)), np.nan)
        pred = np.full_like(grid, np.nan)
        for c in cells:
            if c["step_length_m"] != h:
                continue
            i, j = c_rr.index(c["c_rr"]), slopes.index(c["slope_deg"])
            grid[i, j] = np.nan if c["max_load_kg"] is None else c["max_load_kg"]
            pv = c["predicted_max_load_kg"]
            pred[i, j] = np.nan if pv is None else pv
        fig, ax = plt.subplots(figsize=(1.6 + 1.3 * len(slopes), 1.2 + 1.0 * len(c_rr)))
        im = ax.imshow(grid, cmap="viridis", vmin=0.0, vmax=cap, origin="lower",
                       aspect="auto")
        for i in range(len(c_rr)):
            for j in range(len(slopes)):
                v = "–" if np.isnan(grid[i, j]) else f"{grid[i, j]:.2f}"
                ax.text(j, i, f"{v} kg\n(pred. {pred[i, j]:.1f})", ha="center",
                        va="center", fontsize=8,
                        color="white" if np.nan_to_num(grid[i, j]) < 0.6 * cap else "black")
        ax.set_xticks(range(len(slopes)), [f"{s:g}°" for s in slopes])
        ax.set_yticks(range(len(c_rr)), [f"{c:g}" for c in c_rr])
        ax.set_xlabel("incline (uphill > 0)")
        ax.set_ylabel("floor C_rr")
        ax.set_title(f"largest safe load, step {100 * h:g} cm (pred.: support-polygon margin)",
                     fontsize=9)
        fig.colorbar(im, ax=ax, label="load [kg]")
        fig.tight_layout()
        p = Path(folder) / f"feasibility_step{round(1000 * h)}mm.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)
    return paths


def load_table(path: str | Path | None = None) -> dict:
    """A ``feasibility.json`` (default: the one bundled with the package)."""
    from cartpush_drake import DIAGRAMS_DIR

    p = Path(path) if path is not None else Path(DIAGRAMS_DIR) / DEFAULT_TABLE
    return json.loads(p.read_text())


def max_load(c_rr: float, slope_deg: float, step_length: float, table=None) -> float:
    """The largest safe load [kg] at a floor ``c_rr`` [-], an incline
    ``slope_deg`` [deg] and a step length ``step_length`` [m], interpolated
    (trilinearly; along an axis with one value, that value) in ``table`` (a
    ``feasibility.json`` path or its content; default: the bundled map).

    Raises:
        ValueError: a point outside the table's grid, or a cell without a
            safe load.
    """
    t = table if isinstance(table, dict) else load_table(table)
    cells = {(c["c_rr"], c["slope_deg"], c["step_length_m"]): c["max_load_kg"]
             for c in t["cells"]}
    axes = [sorted({k[i] for k in cells}) for i in range(3)]
    point = (c_rr, slope_deg, step_length)
    brackets = []
    for name, ax, x in zip(("c_rr", "slope_deg", "step_length"), axes, point, strict=True):
        if not ax[0] - 1e-12 <= x <= ax[-1] + 1e-12:
            raise ValueError(f"{name} {x:g} is outside the table ({ax[0]:g} to {ax[-1]:g})")
        j = int(np.clip(np.searchsorted(ax, x) - 1, 0, max(len(ax) - 2, 0)))
        if len(ax) == 1:
            brackets.append(((ax[0], 1.0),))
        else:
            a, b = ax[j], ax[j + 1]
            w = (x - a) / (b - a)
            brackets.append(((a, 1.0 - w), (b, w)))
    total = 0.0
    for (a, wa) in brackets[0]:
        for (b, wb) in brackets[1]:
            for (c, wc) in brackets[2]:
                w = wa * wb * wc
                if w == 0.0:
                    continue
                v = cells.get((a, b, c))
                if v is None:
                    raise ValueError(f"no safe load in the table's cell c_rr {a:g}, "
                                     f"slope {b:g}°, step {c:g} m")
                total += w * v
    return total
