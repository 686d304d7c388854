"""The feasibility map: the largest load the robot pushes safely, by floor, slope and step.

For each cell (the floor's nominal rolling coefficient C_rr, a uniform incline
θ under robot and cart, the step length) the map tests the loads of a grid
(``resolution_kg`` apart, 0 kg to ``max_load_kg``) on the base scenario
(``diagrams/feasibility.yaml``: a 20 s push, realistic sensors, the default
robot side: the change detector, the estimated mass).

**A load's verdict** is the success fraction over ``seeds_per_load`` seeds.
Each seed is a different world: the sensor noise, the moment the load is put
on (uniform over the two steps, one gait cycle, after the step boundary of
the base scenario's ``load.time``; the phase and the time are recorded per
run) and the floor the plant draws (see below). A run **succeeds** when it did
not fall, its ``success`` metric holds (the true centre of pressure of the
feet's contact forces left the contact hull for no more than 50 ms) and the
true CoP did not rest on an edge of that hull (within 1 mm) for longer than
``edge_limit_s`` (``cop_edge_longest_s``: a foot on its edge for longer is
tipping). The per-tick margin ``cop_margin_min_m`` is not the judge by
default: the gait rests each foot on an edge of its contacts at every
step's transition, so its smallest value is about 0 in every walking run;
``cop_margin_m`` adds it when set. A load is **safe** when at least
``safe_fraction`` of its seeds succeed (default 1.0: every seed). The map's
seeds (``seed_start`` on, at least :data:`REPORTING_SEEDS_START`) are
disjoint from every seed the project uses: the tuning range
:data:`TUNING_SEEDS`, on which the map's own settings (the grid, the edge
limit) were chosen, and the held-out studies' reporting seeds, floors and
robots; the JSON records the split (``seed_split``) and every run's seed.

**The search assumes no monotonicity**: a cell's loads are tested in rising
order, each with its seeds one after the other, and the cell stops at the
first unsafe load (as soon as its failures make the safe fraction
unreachable). ``max_load_kg`` is the largest load L such that every grid load
up to L is safe; a failing lighter load caps the verdict whatever heavier loads
would do. A cell safe at ``max_load_kg`` is ``capped``: its value is a lower
bound ("at least"). ``None``: even the empty cart is unsafe. Each round runs
the next seed of every unfinished cell, all cells at once, through the sweep
engine (:func:`cartpush_drake.sweep.run_scenarios`, Dask), so the map scales
with the workers and a run finished before is not run again.

**The gains cover the loads**: every run's gain table
(``preview.table_max_mass_kg``) reaches the estimator's ``max_mass_kg``, the
heaviest estimate it publishes, which must reach ``max_load_kg``: the
scheduler compensates a heavy load as itself, not as the heaviest entry of the
paper's 0–8 kg table.

**The floor is not the robot's**: the controller and the estimator are told
the cell's nominal C_rr (``robot.mu``), the coefficient a user would read off
the floor's class, while the plant draws its own coefficient per run from the
run's seed (``plant.floor_seed`` −1: the ``random_seed``), spread by
``c_rr_spread`` around the nominal (``plant.cart.c_rr_spread``); each run
records the drawn value (``plant_c_rr``). Identifying mu per cell (the
identify-mu study's least-squares fit) costs several runs per cell and is not
done; the JSON's ``conditions`` say so.

The analytic prediction (:func:`predicted_max_load`) is the load whose push,
before the compensation acts, moves the ZMP to ``margin_m`` from the sole's
edge: the push of load m on the incline is m g (mu cos θ + sin θ), it moves
the ZMP by that times z_h / (M g cos θ) (the hand height z_h, the robot's mass
M), backwards to the heel when it is positive, forwards to the toe when the
cart pulls (downhill, sin θ > mu cos θ); the room is the distance of the
planned ZMP (the ankle plus ``walk.zmp_forward_offset``) to that edge.

:func:`max_load` queries a written ``feasibility.json`` conservatively: the
smallest verdict of the grid cells around the query point.
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import math
import time
from pathlib import Path

import numpy as np

# the map's look-ups, here for the users of the study (``feasibility.max_load``)
from cartpush_drake.feasibility_map import (  # noqa: F401
    DEFAULT_TABLE,
    load_table,
    max_load,
    neighbours,
)
from cartpush_drake.robots.nao import SOLE_HEEL_X, SOLE_TOE_X

#: The feasibility table bundled with the package (the full grid).
JSON_NAME = "feasibility.json"
BASE_SCENARIO = "feasibility"
#: The project's tuning range of seeds (inclusive; the held-out studies' split,
#: :data:`cartpush_drake.studies.common.TUNING_SEEDS`, a sibling this module
#: does not import): the map's resolution and edge limit were chosen on it.
TUNING_SEEDS = (1000, 4999)
#: The map's seeds start here or above: above the bundled scenarios' and the
#: studies' seeds, the tuning range, the held-out studies' reporting range
#: (5000-6999) and their floors' and robots' seeds (7000 on).
REPORTING_SEEDS_START = 10_000
#: The random stream of a run's load phase (drawn from its seed).
_PHASE_STREAM = 0x10AD


@dc.dataclass
class FeasibilityConfig:
    """The grid and the criterion of the map.

    Args:
        c_rr: the floors' nominal rolling coefficients [-] (the robot's mu).
        slopes_deg: the inclines, positive uphill [deg].
        step_lengths_m: the step lengths [m].
        resolution_kg: the load grid's spacing [kg]: 1 kg, the scale of the
            seed-to-seed scatter of the largest safe load
            (``benchmarks/RESULTS.md``; a finer grid would resolve the
            particular seeds, not the cell).
        max_load_kg: the heaviest load tested, a whole number of
            ``resolution_kg`` [kg].
        margin_m: the prediction's margin to the sole's edge
            (:func:`predicted_max_load`) [m].
        edge_limit_s: the longest stretch a successful run's true CoP rests
            on an edge of its contacts (``cop_edge_longest_s``) [s]; 0.1 s is
            twice the stretch of the unloaded gait's own step transitions
            (``benchmarks/RESULTS.md``).
        cop_margin_m: when set, a successful run's smallest true-CoP margin
            (``cop_margin_min_m``) is at least this [m]; None: not required.
        duration: each run's length [s].
        base: the base scenario (a bundled name or a path).
        seeds_per_load: the seeds (worlds) each load is judged on.
        safe_fraction: the smallest success fraction of a safe load (1.0:
            every seed).
        seed_start: the first seed of the map (at least
            :data:`REPORTING_SEEDS_START`); cell j (in :meth:`cells` order)
            uses ``seed_start + j * seeds_per_load`` on, the same seeds for
            each of its loads.
        load_window_steps: the load is put on uniformly over this many steps
            after the base scenario's ``load.time`` (2: one gait cycle).
        c_rr_spread: the plant's rolling coefficient is drawn per run within
            ± this fraction of the cell's C_rr (``plant.cart.c_rr_spread``) [-].
    """

    c_rr: tuple = (0.03, 0.07, 0.15)
    slopes_deg: tuple = (-5.0, -2.5, 0.0, 2.5, 5.0)
    step_lengths_m: tuple = (0.02, 0.03, 0.04)
    resolution_kg: float = 1.0  # [kg]
    max_load_kg: float = 12.0  # [kg]
    margin_m: float = 0.005  # [m]
    edge_limit_s: float = 0.1  # [s]
    cop_margin_m: float | None = None  # [m]
    duration: float = 20.0  # [s]
    base: str = BASE_SCENARIO
    seeds_per_load: int = 5
    safe_fraction: float = 1.0
    seed_start: int = REPORTING_SEEDS_START
    load_window_steps: float = 2.0
    c_rr_spread: float = 0.3  # [-]

    @classmethod
    def quick(cls) -> FeasibilityConfig:
        """The short map: the nominal floor, level and 5° uphill, 3 cm steps;
        0 and 4 kg, 2 seeds each (at most 8 runs)."""
        return cls(c_rr=(0.07,), slopes_deg=(0.0, 5.0), step_lengths_m=(0.03,),
                   resolution_kg=4.0, max_load_kg=4.0, seeds_per_load=2)

    def validate(self) -> None:
        """Raise ValueError on a grid or criterion the map cannot use."""
        if not (self.c_rr and self.slopes_deg and self.step_lengths_m):
            raise ValueError("feasibility: c_rr, slopes_deg and step_lengths_m need a value each")
        if not self.resolution_kg > 0:
            raise ValueError(f"feasibility.resolution_kg must be > 0, got {self.resolution_kg}")
        n = self.max_load_kg / self.resolution_kg
        if not (self.max_load_kg >= 0 and abs(n - round(n)) < 1e-9):
            raise ValueError(f"feasibility.max_load_kg ({self.max_load_kg}) must be a whole "
                             f"number of resolution_kg ({self.resolution_kg})")
        if not 1 <= self.seeds_per_load <= 1000:
            raise ValueError(f"feasibility.seeds_per_load must be 1..1000, "
                             f"got {self.seeds_per_load}")
        if not 0 < self.safe_fraction <= 1:
            raise ValueError(f"feasibility.safe_fraction must be in (0, 1], "
                             f"got {self.safe_fraction}")
        if self.seed_start < REPORTING_SEEDS_START:
            raise ValueError(f"feasibility.seed_start must be >= {REPORTING_SEEDS_START} "
                             f"(the seeds below are the project's), got {self.seed_start}")
        if not self.load_window_steps >= 0:
            raise ValueError("feasibility.load_window_steps must be >= 0")
        if not 0 <= self.c_rr_spread < 1:
            raise ValueError(f"feasibility.c_rr_spread must be in [0, 1), "
                             f"got {self.c_rr_spread}")
        if not self.margin_m >= 0:
            raise ValueError(f"feasibility.margin_m must be >= 0 m, got {self.margin_m}")
        if not self.edge_limit_s >= 0:
            raise ValueError(f"feasibility.edge_limit_s must be >= 0 s, "
                             f"got {self.edge_limit_s}")

    def loads(self) -> np.ndarray:
        """The load grid, 0 to ``max_load_kg`` [kg]."""
        n = int(round(self.max_load_kg / self.resolution_kg))
        return self.resolution_kg * np.arange(n + 1)

    def cells(self) -> list[tuple[float, float, float]]:
        """The cells (C_rr, slope, step length), step length outermost."""
        return [(c, s, h) for h in self.step_lengths_m for c in self.c_rr
                for s in self.slopes_deg]

    def allowed_failures(self) -> int:
        """The failing seeds a safe load may have."""
        return int(math.floor((1.0 - self.safe_fraction) * self.seeds_per_load + 1e-9))

    def seed(self, cell_index: int, k: int) -> int:
        """The seed of run ``k`` of each load of cell ``cell_index``."""
        return int(self.seed_start + cell_index * self.seeds_per_load + k)

    def seed_range(self) -> tuple[int, int]:
        """The first and the last seed of the map."""
        return self.seed(0, 0), self.seed(len(self.cells()) - 1, self.seeds_per_load - 1)


def load_phase(seed: int) -> float:
    """The load's phase of a run, uniform in [0, 1) and drawn from its ``seed``
    (a stream of its own: the noise streams are not disturbed)."""
    return float(np.random.default_rng((int(seed), _PHASE_STREAM)).uniform())


def load_time(base_time: float, step_period: float, window_steps: float, seed: int) -> float:
    """When run ``seed`` puts the load on [s]: ``base_time`` plus its phase
    times ``window_steps`` steps of ``step_period`` [s], rounded to 1 ms."""
    return round(base_time + load_phase(seed) * window_steps * step_period, 3)


def run_overrides(config: FeasibilityConfig, cell: tuple[float, float, float], load_kg: float,
                  seed: int, time_s: float, table_max_kg: float) -> dict:
    """The scenario overrides of one run: the cell's floor (the robot told its
    nominal C_rr, the plant drawing its own from the seed), incline and step,
    the load [kg] and its time [s], the seed, the gain table up to
    ``table_max_kg`` [kg]."""
    c_rr, slope_deg, step_length = cell
    return {"floor.rolling_coefficient": c_rr, "floor.slope_deg": slope_deg,
            "robot.mu": c_rr, "walk.step_length": step_length,
            "load.mass_kg": float(load_kg), "load.time": float(time_s),
            "random_seed": int(seed), "plant.floor_seed": -1,
            "plant.cart.c_rr_spread": float(config.c_rr_spread),
            "preview.table_max_mass_kg": float(table_max_kg)}


def run_succeeded(row: dict, edge_limit_s: float, cop_margin_m: float | None = None) -> bool:
    """Whether a run succeeded: it finished (``status`` ok: no fall, no error),
    its ``success`` metric is true, its true CoP rested on an edge of its
    contacts for at most ``edge_limit_s`` (``cop_edge_longest_s``) [s], and,
    when ``cop_margin_m`` is given, its smallest true-CoP margin
    ``cop_margin_min_m`` is at least that [m]. A missing or NaN figure fails."""
    def at_most(key, limit):
        v = row.get(key)
        return v is not None and bool(v <= limit)

    def at_least(key, limit):
        v = row.get(key)
        return v is not None and bool(v >= limit)

    return (row.get("status") == "ok" and not row.get("fell")
            and row.get("success") is not None and bool(row.get("success"))
            and at_most("cop_edge_longest_s", edge_limit_s + 1e-9)
            and (cop_margin_m is None or at_least("cop_margin_min_m", cop_margin_m)))


@dc.dataclass
class _Cell:
    """The search state of one cell: the load under test and its seeds' runs."""

    index: int
    c_rr: float
    slope_deg: float
    step_length_m: float
    load: int = 0  # the grid index under test
    k: int = 0  # the next seed of that load
    failures: int = 0  # failing seeds at that load
    first_unsafe: int | None = None  # the grid index of the first unsafe load
    done: bool = False
    tested: list = dc.field(default_factory=list)  # per load: {"load_kg", "runs": [...]}

    @property
    def key(self) -> tuple[float, float, float]:
        return self.c_rr, self.slope_deg, self.step_length_m

    def record(self, run: dict, ok: bool, config: FeasibilityConfig, n_loads: int) -> None:
        """Adds the outcome of the next seed and moves the search on."""
        if self.k == 0:
            self.tested.append({"load_kg": run["load_kg"], "runs": []})
        self.tested[-1]["runs"].append(run)
        self.failures += not ok
        self.k += 1
        if self.failures > config.allowed_failures():  # the load is unsafe: stop
            self.first_unsafe, self.done = self.load, True
        elif self.k == config.seeds_per_load:  # safe: the next load
            self.load, self.k, self.failures = self.load + 1, 0, 0
            self.done = self.load == n_loads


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
        progress: a progress bar per round.
        client: a Dask client to use instead of starting one.
        simulate_fn: what each task runs instead of ``simulate`` (tests).

    Raises:
        ValueError: a bad config, or a base scenario whose estimator cannot
            reach ``max_load_kg`` or that has a load schedule (``load.events``).
    """
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.sweep import apply_overrides, run_scenarios, sweep_client
    from cartpush_drake.sweep.engine import SWEEP_MARKER

    config = config or FeasibilityConfig()
    config.validate()
    base = load_scenario(config.base)
    base.duration = config.duration
    if base.load.events:
        raise ValueError("feasibility: the base scenario must put one load on (load.mass_kg, "
                         "load.time), not a schedule (load.events)")
    if base.estimator.max_mass_kg < config.max_load_kg:
        raise ValueError(f"feasibility: max_load_kg {config.max_load_kg:g} is above the base "
                         f"scenario's estimator.max_mass_kg {base.estimator.max_mass_kg:g}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / SWEEP_MARKER).write_text("a feasibility map of cartpush-drake (a sweep folder): "
                                    "continued, never replaced, by the next run into it\n")
    table_max = max(config.max_load_kg, base.estimator.max_mass_kg,
                    base.preview.table_max_mass_kg)
    loads = config.loads()
    cells = [_Cell(j, *c) for j, c in enumerate(config.cells())]
    t0 = time.perf_counter()
    n_runs, wall_times = 0, []
    own = contextlib.nullcontext(client) if client is not None \
        else sweep_client(workers, scheduler)
    with own as client:
        n_workers = len(client.scheduler_info().get("workers", {}))
        while True:
            batch = []
            for cell in cells:
                if cell.done:
                    continue
                seed = config.seed(cell.index, cell.k)
                t_load = load_time(base.load.time, base.walk.step_period,
                                   config.load_window_steps, seed)
                ov = run_overrides(config, cell.key, loads[cell.load], seed, t_load, table_max)
                batch.append((cell, seed, t_load, ov, apply_overrides(base, ov)))
            if not batch:
                break
            res = run_scenarios([(ov, s) for *_, ov, s in batch], out, client=client,
                                plots=False, progress=progress, simulate_fn=simulate_fn)
            n_runs += res.executed
            for (cell, seed, t_load, _, _), row in zip(batch, res.rows, strict=True):
                ok = run_succeeded(row, config.edge_limit_s, config.cop_margin_m)
                window = config.load_window_steps * base.walk.step_period
                cell.record(_run_entry(row, ok, float(loads[cell.load]), seed, t_load,
                                       base.load.time, window), ok, config, len(loads))
                if row.get("wall_time_s") is not None:
                    wall_times.append(float(row["wall_time_s"]))
    wall = time.perf_counter() - t0
    table = _table(config, base, cells, loads, wall, n_workers, n_runs, wall_times, table_max)
    from cartpush_drake.reporting.outputs import dumps

    tmp = out / f".{JSON_NAME}.tmp"
    tmp.write_text(dumps(table))
    tmp.replace(out / JSON_NAME)
    plot(table, out)
    return table


def _mm(x):
    return None if x is None or not math.isfinite(float(x)) else 1e3 * float(x)


def _run_entry(row: dict, ok: bool, load_kg: float, seed: int, t_load: float,
               base_time: float, window: float) -> dict:
    """What the JSON keeps of one run."""
    def num(key):
        v = row.get(key)
        return None if v is None else float(v)

    return {"load_kg": load_kg, "seed": seed, "load_time_s": t_load,
            "phase": (t_load - base_time) / window if window > 0 else 0.0,
            "succeeded": ok, "status": row.get("status"),
            "success": None if row.get("success") is None else bool(row.get("success")),
            "cop_margin_mm": _mm(row.get("cop_margin_min_m")),
            "cop_outside_longest_s": num("cop_outside_longest_s"),
            "cop_edge_longest_s": num("cop_edge_longest_s"),
            "cop_edge_fraction": num("cop_edge_fraction"),
            "zmp_margin_mm": _mm(row.get("zmp_margin_min_m")),
            "plant_c_rr": num("plant_c_rr"), "mass_estimate_kg": num("mass_estimate_kg"),
            "hand_height_m": num("hand_height_m"), "run_key": row.get("run_key")}


def _min_or_none(values):
    values = [v for v in values if v is not None]
    return min(values) if values else None


def _max_or_none(values):
    values = [v for v in values if v is not None]
    return max(values) if values else None


def _table(config, base, cells, loads, wall, n_workers, n_runs, wall_times,
           table_max) -> dict:
    m_c = base.cart.own_mass
    entries = []
    for c in cells:
        safe = c.first_unsafe if c.first_unsafe is not None else len(loads)  # safe loads
        best = c.tested[safe - 1]["runs"] if safe > 0 else []
        runs = [r for t in c.tested for r in t["runs"]]
        heights = [r["hand_height_m"] for r in runs if r["hand_height_m"] is not None]
        z_h = float(np.mean(heights)) if heights else None
        pred = None if z_h is None else predicted_max_load(
            c.c_rr, c.slope_deg, hand_height=z_h, robot_mass=base.preview.robot_mass,
            zmp_forward_offset=base.walk.zmp_forward_offset, margin_m=config.margin_m,
            cart_mass=m_c)
        tried = []
        for t in c.tested:
            n_ok = sum(r["succeeded"] for r in t["runs"])
            tried.append({"load_kg": t["load_kg"],
                          "passed": len(t["runs"]) == config.seeds_per_load
                          and len(t["runs"]) - n_ok <= config.allowed_failures(),
                          "seeds_run": len(t["runs"]), "successes": n_ok,
                          "success_fraction": n_ok / len(t["runs"]),
                          "cop_margin_min_mm": _min_or_none(r["cop_margin_mm"] for r in t["runs"]),
                          "edge_longest_s": _max_or_none(r["cop_edge_longest_s"]
                                                         for r in t["runs"]),
                          "runs": t["runs"]})
        entries.append({
            "c_rr": c.c_rr, "slope_deg": c.slope_deg, "step_length_m": c.step_length_m,
            "max_load_kg": float(loads[safe - 1]) if safe > 0 else None,
            "capped": safe == len(loads),
            "first_unsafe_load_kg": None if c.first_unsafe is None
            else float(loads[c.first_unsafe]),
            "margin_mm": _min_or_none(r["cop_margin_mm"] for r in best),
            "edge_longest_s": _max_or_none(r["cop_edge_longest_s"] for r in best),
            "robot_view_margin_mm": _min_or_none(r["zmp_margin_mm"] for r in best),
            "runs": len(runs),
            "seeds": [config.seed(c.index, k) for k in range(config.seeds_per_load)],
            "predicted_max_load_kg": None if pred is None else min(pred, config.max_load_kg),
            "hand_height_m": z_h,
            "tried": tried,
        })
    first, last = config.seed_range()
    return {
        "cells": entries,
        "settings": {**{k: (list(v) if isinstance(v, tuple) else v)
                        for k, v in dc.asdict(config).items()},
                     "criterion": "a load is safe when at least safe_fraction of its "
                                  "seeds_per_load runs succeed: no fall, success (the true "
                                  "CoP outside the contact hull for at most 50 ms), "
                                  "cop_edge_longest_s <= edge_limit_s (the true CoP on an "
                                  "edge of the contacts no longer than that) and, when "
                                  "cop_margin_m is set, cop_margin_min_m >= cop_margin_m",
                     "search": "loads in rising order on the resolution grid; max_load_kg is "
                               "the largest load up to which every tested load is safe (no "
                               "monotonicity assumed); a load stops at its first failing "
                               "seed; capped: safe at max_load_kg (a lower bound)",
                     "mu": "the cell's nominal C_rr, for the controller and the estimator; "
                           "the plant draws its own (see conditions)",
                     "sensors": "realistic (the base scenario's)",
                     "mass": "estimated (change trigger)",
                     "prediction": {"hand_height_m": "the cell's runs' mean hand height",
                                    "robot_mass_kg": base.preview.robot_mass,
                                    "zmp_forward_offset_m": base.walk.zmp_forward_offset,
                                    "cart_mass_kg": m_c}},
        "conditions": {
            "robot_mu": "the cell's nominal C_rr (robot.mu): mu is not identified per cell "
                        "(the identify-mu fit costs several runs per cell)",
            "plant_c_rr": f"drawn per run from its seed (plant.floor_seed -1: the "
                          f"random_seed) within ±{100 * config.c_rr_spread:g} % of the "
                          f"cell's C_rr (plant.cart.c_rr_spread); each run records plant_c_rr",
            "load_time": f"uniform over {config.load_window_steps:g} steps of "
                         f"{base.walk.step_period:g} s after {base.load.time:g} s (a step "
                         f"boundary), drawn from the run's seed; each run records "
                         f"load_time_s and phase",
            "gain_table_max_kg": table_max,
            "gain_table": "0 kg to gain_table_max_kg, 1 kg apart (preview.table_max_mass_kg): "
                          "every load of the grid is compensated as itself",
            "estimator_max_mass_kg": base.estimator.max_mass_kg,
            "plant": "the base scenario's (the controller's own model but for the floor)",
        },
        "seed_split": {"tuning": list(TUNING_SEEDS), "reporting": [first, last],
                       "rule": "cell j's runs use seeds seed_start + j * seeds_per_load + k, "
                               "k < seeds_per_load, the same for each of its loads",
                       "chosen_on_tuning": "the load grid (resolution_kg) and the edge "
                                           "limit (edge_limit_s) were chosen on runs of "
                                           "tuning seeds; no setting was chosen on the "
                                           "map's seeds, which no other study uses"},
        "wall_time_s": wall, "workers": n_workers, "runs_executed": n_runs,
        "runs_total": sum(e["runs"] for e in entries),
        "run_wall_time_s_mean": float(np.mean(wall_times)) if wall_times else None,
    }


def _shown(cell: dict) -> str:
    """A cell's verdict as text: "–" (none), "≥12" (capped), "7"."""
    v = cell["max_load_kg"]
    if v is None:
        return "–"
    return f"≥{v:g}" if cell.get("capped") else f"{v:g}"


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
        text = np.full(grid.shape, "", dtype=object)
        for c in cells:
            if c["step_length_m"] != h:
                continue
            i, j = c_rr.index(c["c_rr"]), slopes.index(c["slope_deg"])
            grid[i, j] = np.nan if c["max_load_kg"] is None else c["max_load_kg"]
            pv = c["predicted_max_load_kg"]
            pred[i, j] = np.nan if pv is None else pv
            text[i, j] = _shown(c)
        fig, ax = plt.subplots(figsize=(1.6 + 1.3 * len(slopes), 1.2 + 1.0 * len(c_rr)))
        im = ax.imshow(grid, cmap="viridis", vmin=0.0, vmax=max(cap, 1e-9), origin="lower",
                       aspect="auto")
        for i in range(len(c_rr)):
            for j in range(len(slopes)):
                ax.text(j, i, f"{text[i, j] or '–'} kg\n(pred. {pred[i, j]:.1f})",
                        ha="center", va="center", fontsize=8,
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
