"""The route planner: planning times on the bundled maps; the planned routes in full physics.

Plans (:func:`cartpush_drake.path_planning.plan_route`, the robot and cart of
``route_locomanip``, the bundled feasibility map) for each case of
:data:`CASES` ``--repeats`` times and reports the median and the largest
planning wall time [s] with the chosen gait, length, planned time and the
per-waypoint largest C_rr; then (unless ``--no-physics``) walks each planned
route in full physics, the scenario ``cartpush-drake plan`` writes
(:func:`cartpush_drake.studies.route_planning.planned_scenario`: realistic
sensors, estimated mass, the default robot side, the controller's own plant
with the cart on swivel casters, the load on from 0 s), two at a time, and
reports ``fell``, the route metrics, the torso's largest tilt, the estimate
and the false triggers, and the run's obstacle metrics (the footprint's
smallest distance to the map's walls at the true poses and whether it touched
one; the walls are not bodies of the plant).

    python benchmarks/bench_planning.py [--repeats N] [--no-physics] [--seeds S ...] [--out FILE]
    python benchmarks/bench_planning.py --replan [--seeds S ...] [--out FILE]

``--replan`` walks the bundled scenarios whose robot plans its own route and
plans again when its load estimate changes (:data:`PLANNED`) instead, and
reports each replan's time, load and the gait walked at the end.
"""

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

from _common import emit

#: name -> (map file under diagrams/maps, load [kg], goal (x [m], y [m], heading [deg])).
CASES = {
    "carpet_5kg": ("carpet_room.yml", 5.0, (3.0, 0.0, 0.0)),
    "carpet_7kg": ("carpet_room.yml", 7.0, (3.0, 0.0, 0.0)),
    "carpet_8kg": ("carpet_room.yml", 8.0, (3.0, 0.0, 0.0)),
    "doorway_3kg": ("doorway.yml", 3.0, (1.8, 0.9, 90.0)),
}


def _plan(name):
    from cartpush_drake import DIAGRAMS_DIR
    from cartpush_drake.path_planning import load_planning_map, plan_route
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.studies.route_planning import DEFAULT_BASE, planning_geometry

    file, load, (x, y, heading) = CASES[name]
    world = load_planning_map(DIAGRAMS_DIR / "maps" / file)
    geometry = planning_geometry(load_scenario(DEFAULT_BASE))
    return world, geometry, lambda: plan_route(world, load, (x, y, math.radians(heading)),
                                               geometry=geometry)


def plan_times(name: str, repeats: int) -> dict:
    _, _, run = _plan(name)
    times, route = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        route = run()
        times.append(time.perf_counter() - t0)
    return {"planning_time_median_s": statistics.median(times),
            "planning_time_max_s": max(times), "repeats": repeats,
            "step_length_m": route.step_length, "length_m": route.length_m,
            "planned_time_s": route.time_s, "waypoints": len(route.waypoints),
            "c_rr_max": max(s["c_rr_max"] for s in route.stretches),
            "gaits": {f"{k:g}": v for k, v in route.gaits.items()},
            "expansions": route.expansions}


def walk(name: str, seed: int | None = None) -> dict:
    import yaml

    from cartpush_drake import DIAGRAMS_DIR
    from cartpush_drake.evaluation.metrics import walk_summary
    from cartpush_drake.scenario import parse_scenario
    from cartpush_drake.simulation import simulate
    from cartpush_drake.studies.route_planning import DEFAULT_BASE, planned_scenario

    world, _, run = _plan(name)
    route = run()
    text = yaml.safe_dump(planned_scenario(route, world, DEFAULT_BASE), sort_keys=False)
    if seed is not None:  # another world: sensor noise and plant draws
        text += f"random_seed: {seed}\n"
    sc = parse_scenario(text, source=f"bench_planning:{name}", base_dir=DIAGRAMS_DIR)
    r = simulate(sc)
    m = r.metrics
    return {name: {
        "fell": m["fell"], "fall_time_s": m.get("fall_time_s"),
        "route_completed": m.get("route_completed"), "route_time_s": m.get("route_time_s"),
        "planned_time_s": route.time_s,
        "cart_goal_position_error_m": m.get("cart_goal_position_error_m"),
        "cart_goal_heading_error_deg": m.get("cart_goal_heading_error_deg"),
        "cart_path_error_max_m": m.get("cart_path_error_max_m"),
        "torso_tilt_max_deg": walk_summary(r)["torso_tilt_max_deg"],
        "mass_estimate_kg": m.get("mass_estimate_kg"),
        "false_triggers": m.get("false_triggers"),
        "false_trigger_times_s": m.get("false_trigger_times_s"),
        "obstacle_clearance_min_m": m.get("obstacle_clearance_min_m"),
        "obstacle_contact": m.get("obstacle_contact"),
        "random_seed": sc.random_seed,
    }}


#: The bundled scenarios with a route the robot plans itself and plans again
#: (``route.plan``), walked with ``--replan``.
PLANNED = ("route_planned", "route_planned_lighter", "route_planned_heavy")


def walk_planned(name: str, seed: int | None = None) -> dict:
    """A bundled ``route.plan`` scenario in full physics: the route metrics,
    and each replan's time, load and gait from the logged series."""
    import dataclasses as dc

    import numpy as np

    from cartpush_drake.evaluation.metrics import walk_summary
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import simulate

    sc = load_scenario(name)
    if seed is not None:
        sc = dc.replace(sc, random_seed=seed)
    r = simulate(sc)
    m, s = r.metrics, r.series
    t = np.asarray(s["t"])
    count, load = np.ravel(s["replans"]), np.ravel(s["planned_load"])
    changes = np.nonzero(np.diff(count))[0] + 1
    rp = r.route_plan
    cart_y = np.ravel(np.asarray(s["cart_pose"])[1])
    return {name: {
        "fell": m["fell"], "fall_time_s": m.get("fall_time_s"),
        "route_completed": m.get("route_completed"), "route_time_s": m.get("route_time_s"),
        "cart_goal_position_error_m": m.get("cart_goal_position_error_m"),
        "cart_goal_heading_error_deg": m.get("cart_goal_heading_error_deg"),
        "torso_tilt_max_deg": walk_summary(r)["torso_tilt_max_deg"],
        "mass_estimate_kg": m.get("mass_estimate_kg"),
        "false_triggers": m.get("false_triggers"),
        "false_trigger_times_s": m.get("false_trigger_times_s"),
        "replans": int(count[-1]),
        "replan_times_s": [float(t[i]) for i in changes],
        "replan_loads_kg": [float(load[i]) for i in changes],
        "route_infeasible": bool(np.ravel(s["route_infeasible"])[-1]),
        "final_step_length_m": rp.walk.step_length,
        "cart_y_abs_max_m": float(np.max(np.abs(cart_y))),
        "random_seed": sc.random_seed,
    }}


def main(argv=None) -> dict:
    from concurrent.futures import ProcessPoolExecutor

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--no-physics", action="store_true")
    p.add_argument("--seeds", type=int, nargs="*", default=None,
                   help="walk each route once per seed (default: the scenario's own)")
    p.add_argument("--replan", action="store_true",
                   help="walk the bundled route.plan scenarios (PLANNED) instead")
    p.add_argument("names", nargs="*", default=None)
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    if a.replan:
        out = {"replan": {}}
        names = a.names or list(PLANNED)
        with ProcessPoolExecutor(max_workers=2) as pool:
            jobs = [(n, s) for n in names for s in (a.seeds or [None])]
            results = pool.map(walk_planned, [n for n, _ in jobs], [s for _, s in jobs])
            for (n, s), r in zip(jobs, results, strict=True):
                out["replan"].update(r if s is None else {f"{n}_seed{s}": r[n]})
        return emit(out, a.out, indent=1, default=float)
    a.names = a.names or list(CASES)
    out = {"planning": {n: plan_times(n, a.repeats) for n in a.names}}
    if not a.no_physics:
        out["physics"] = {}
        with ProcessPoolExecutor(max_workers=2) as pool:
            jobs = [(n, s) for n in a.names for s in (a.seeds or [None])]
            results = pool.map(walk, [n for n, _ in jobs], [s for _, s in jobs])
            for (n, s), r in zip(jobs, results, strict=True):
                out["physics"].update(r if s is None else {f"{n}_seed{s}": r[n]})
    out["summary"] = {
        "planning_time_max_s": max(v["planning_time_max_s"] for v in out["planning"].values()),
        "all_upright": None if a.no_physics else not any(
            v["fell"] for v in out["physics"].values())}
    return emit(out, a.out, indent=1, default=float)


if __name__ == "__main__":
    main(sys.argv[1:])
