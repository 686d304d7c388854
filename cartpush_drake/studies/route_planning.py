"""``cartpush-drake plan``: a route planned on a floor map with the robot's own
limits (:mod:`cartpush_drake.path_planning`), written as ``plan.json``, a top
view ``plan.png`` and ``route.yaml``, a scenario that walks it in full physics.

The robot and cart geometry (the hands' reach to the cart frame, the steering
axle, the wheels, the gait's timing and the route limits) come from a
multibody scenario, by default ``route_locomanip`` (realistic sensors, the
default robot side, the cart on swivel casters).
"""

from __future__ import annotations

import dataclasses as dc
import math
from pathlib import Path

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.diagrams.planned_route import planning_geometry
from cartpush_drake.path_planning import (
    PlannedRoute,
    PlanningMap,
    load_planning_map,
    plan_route,
    plot_plan,
)
from cartpush_drake.reporting.outputs import atomic_output_dir, dumps
from cartpush_drake.scenario import load_scenario

#: The scenario whose robot and cart a plan is made for, by default.
DEFAULT_BASE = "route_locomanip"
#: The time a planned scenario runs beyond the plan (the stand, the start and
#: stop steps, the end check) [s].
DURATION_MARGIN_S = 15.0


def planned_scenario(route: PlannedRoute, world: PlanningMap, base: str) -> dict:
    """``route.yaml``: ``base`` walking the planned route on the map's floor, the
    load on the cart from the start (``load.events`` at 0 s) and the
    estimator's empty-cart baseline from the bundled calibration
    (``diagrams/events/calibration.json``, an empty-cart walk of the events
    robot on the 0.07 floor with another seed: the robot is told the empty
    cart, not the load), the run ending at the last goal."""
    calibration = DIAGRAMS_DIR / "events" / "calibration.json"
    return {
        "base": base,
        "description": f"Planned: {route.load_kg:g} kg, {100 * route.step_length:g} cm steps, "
                       f"{route.length_m:.2f} m in {route.time_s:.0f} s",
        "duration": float(math.ceil(route.time_s + DURATION_MARGIN_S)),
        "floor": {**dc.asdict(world.floor),
                  "obstacles": [dc.asdict(o) for o in world.obstacles]},
        "walk": {"step_length": route.step_length},
        "estimator": {"calibration_file": str(calibration)},
        "load": {"events": [{"time": 0.0, "mass_kg": route.load_kg}] if route.load_kg > 0
                 else []},
        "route": {"waypoints": [{k: round(v, 6) + 0.0 for k, v in dc.asdict(w).items()}
                                for w in route.waypoints],
                  "limits": {"max_step_length": route.step_length,
                             "min_turn_radius": route.turn_radius},
                  "end_at_last_goal": True},
    }


def plan(map_file: str | Path, load_kg: float, goal, out_dir: str | Path, *,
         base: str = DEFAULT_BASE) -> tuple[PlannedRoute, list[Path]]:
    """Plans a route on the map file for ``load_kg`` to ``goal`` (x [m], y [m],
    heading [deg] of the cart frame C) and writes ``plan.json``, ``plan.png``
    and ``route.yaml`` into ``out_dir`` (replaced as a whole, only on success).

    Raises:
        ValueError: one line: a bad map, an unreachable or infeasible goal.
    """
    import yaml

    world = load_planning_map(map_file)
    scenario = load_scenario(base)
    if scenario.model != "multibody":
        raise ValueError(f"--scenario {base}: a plan needs a multibody scenario")
    geometry = planning_geometry(scenario)
    x, y, heading = (float(v) for v in goal)
    route = plan_route(world, load_kg, (x, y, math.radians(heading)), geometry=geometry)
    with atomic_output_dir(out_dir) as (tmp, written):
        out = route.to_json()
        out.update({"map": str(Path(map_file)), "scenario": base,
                    "goal_heading_deg": heading})
        (tmp / "plan.json").write_text(dumps(out))
        plot_plan(route, world, tmp / "plan.png", geometry=geometry)
        text = yaml.safe_dump(planned_scenario(route, world, base), sort_keys=False)
        (tmp / "route.yaml").write_text(
            f"# written by cartpush-drake plan {Path(map_file).name} --load {load_kg:g}\n"
            + text)
    return route, written
