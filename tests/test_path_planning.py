"""The route planner on floor maps: the gait and the way chosen by the
feasibility map's limits, the planned waypoints reproducing the planned path
through the route planner the robot walks, the footprint off the obstacles,
one-line errors, the map file and ``cartpush-drake plan``.

Every plan here uses the robot and cart of ``route_locomanip`` (the CLI's
default) and the bundled feasibility map."""

import json
import math

import numpy as np
import pytest

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.cli import main
from cartpush_drake.feasibility_map import load_table, max_load
from cartpush_drake.path_planning import (
    Area,
    PlanningMap,
    load_planning_map,
    plan_route,
)
from cartpush_drake.robots.floor import FloorObstacle, FloorPatch
from cartpush_drake.routes import RouteConfig, RouteLimits, cart_path
from cartpush_drake.scenario import load_scenario
from cartpush_drake.studies.route_planning import DEFAULT_BASE, planning_geometry

MAPS = DIAGRAMS_DIR / "maps"
CARPET_GOAL = (3.0, 0.0, 0.0)
DOOR_GOAL = (1.8, 0.9, math.pi / 2)


@pytest.fixture(scope="module")
def geometry():
    return planning_geometry(load_scenario(DEFAULT_BASE))


@pytest.fixture(scope="module")
def carpet_room():
    return load_planning_map(MAPS / "carpet_room.yml")


@pytest.fixture(scope="module")
def table():
    return load_table(None)


def _samples(route, geometry, ds=0.01):
    """C's and the footprint's poses along the planned route, by the route
    planner the robot walks (``routes.cart_path`` from the waypoints)."""
    path = cart_path(route.start, RouteConfig(
        waypoints=route.waypoints,
        limits=RouteLimits(max_step_length=route.step_length,
                           min_turn_radius=route.turn_radius)),
        axle_x=geometry.axle_x)
    s = np.arange(0.0, path.length + 1e-9, ds)
    return path, np.array([path.point(v) for v in s])


@pytest.mark.parametrize("load, step, through", [
    (5.0, 0.04, True),    # the carpet carries 6.75 kg at 4 cm: straight on, fastest gait
    (7.0, 0.03, True),    # 4 cm no longer carries it there, 3 cm (7.25 kg) does
    (8.0, 0.04, False),   # no gait carries 8.25 kg on the carpet at 3-4 cm: around it
])
def test_the_gait_and_the_way_follow_the_feasibility_map(carpet_room, geometry, table,
                                                          load, step, through):
    """On the carpet room (a C_rr 0.15 patch across the straight way, the bare
    floor 0.07): the planner takes the fastest of (straight on with the
    longest step the carpet carries, around the carpet with 4 cm steps), and
    every stretch carries the load plus the 0.25 kg margin by the map, checked
    against ``max_load`` directly."""
    r = plan_route(carpet_room, load, CARPET_GOAL, geometry=geometry, table=table)
    assert r.step_length == pytest.approx(step)
    worst = max(s["c_rr_max"] for s in r.stretches)
    straight = CARPET_GOAL[0] - r.start[0]
    if through:
        assert worst == pytest.approx(0.15)
        assert r.length_m == pytest.approx(straight, abs=1e-6)
        assert len(r.waypoints) == 1
    else:
        assert worst == pytest.approx(0.07)
        assert r.length_m > straight + 0.5
    for s in r.stretches:
        assert s["max_load_kg"] == pytest.approx(max_load(s["c_rr_max"], 0.0, step, table))
        assert s["max_load_kg"] >= load + 0.25
    # A longer step than the one chosen does not carry it on the carpet.
    for longer in (v for v in (0.03, 0.04) if v > step + 1e-9 or not through):
        assert max_load(0.15, 0.0, longer, table) < load + 0.25


def test_the_waypoints_reproduce_the_planned_path(carpet_room, geometry, table):
    """The ``route:`` waypoints of the around-the-carpet plan (8 kg), walked by
    ``routes.cart_path`` (the robot's own route planner), end at the goal
    within 1 mm and 0.01° and have the planned length within 1 mm; no wheel
    of the cart touches the carpet on the way (its four contact points,
    sampled every centimetre, against the patch)."""
    r = plan_route(carpet_room, 8.0, CARPET_GOAL, geometry=geometry, table=table)
    path, poses = _samples(r, geometry)
    end = path.arrivals[-1].pose
    assert end[0] == pytest.approx(CARPET_GOAL[0], abs=1e-3)
    assert end[1] == pytest.approx(CARPET_GOAL[1], abs=1e-3)
    assert math.degrees(abs(math.remainder(end[2] - CARPET_GOAL[2], 2 * math.pi))) < 0.01
    assert path.length == pytest.approx(r.length_m, abs=1e-3)
    carpet = carpet_room.floor.patches[0]
    for x, y, yaw in poses:
        c, s = math.cos(yaw), math.sin(yaw)
        for wx, wy in geometry.wheels():
            px, py = x + c * wx - s * wy, y + s * wx + c * wy
            assert not (carpet.x_min <= px <= carpet.x_max and carpet.y_min <= py <= carpet.y_max)


def test_a_polygon_patch_is_planned_by_its_shape(carpet_room, geometry, table, tmp_path):
    """The carpet room's carpet as polygons, 8 kg (which the carpet does not
    carry at 3-4 cm): a diamond across the straight way is gone round (longer
    than straight, no wheel on it, sampled every centimetre); a C-shaped
    carpet whose bounding box holds the whole straight way and the goal but
    whose slot (y −0.3 to 0.3 m, open towards the robot) holds the way lets
    the cart go straight through with 4 cm steps, which the box would not;
    the top view draws it; the bundled ``rug_slot.yml`` map holds the same C
    and plans the same."""
    import copy

    diamond = FloorPatch(polygon=[[1.2, 0.0], [1.6, -0.7], [2.0, 0.0], [1.6, 0.7]],
                         rolling_coefficient=0.15, name="diamond")
    world = copy.deepcopy(carpet_room)
    world.floor.patches = [diamond]
    r = plan_route(world, 8.0, CARPET_GOAL, geometry=geometry, table=table)
    assert r.length_m > CARPET_GOAL[0] - r.start[0] + 0.3
    _, poses = _samples(r, geometry)
    for x, y, yaw in poses:
        c, s = math.cos(yaw), math.sin(yaw)
        for wx, wy in geometry.wheels():
            assert not diamond.contains(x + c * wx - s * wy, y + s * wx + c * wy)
    slot = FloorPatch(polygon=[[1.2, 0.3], [3.7, 0.3], [3.7, -0.3], [1.2, -0.3], [1.2, -1.2],
                               [3.9, -1.2], [3.9, 1.2], [1.2, 1.2]],
                      rolling_coefficient=0.15, name="C")
    slot.validate("C")
    x0, x1, y0, y1 = slot.bounds()
    assert x0 <= 1.2 and x1 >= CARPET_GOAL[0] + 0.5 and y0 < -0.3 and y1 > 0.3
    world.floor.patches = [slot]
    r = plan_route(world, 8.0, CARPET_GOAL, geometry=geometry, table=table)
    assert r.step_length == pytest.approx(0.04) and len(r.waypoints) == 1
    assert r.length_m == pytest.approx(CARPET_GOAL[0] - r.start[0], abs=1e-6)
    assert max(st["c_rr_max"] for st in r.stretches) == pytest.approx(0.07)
    from cartpush_drake.path_planning import plot_plan

    plot_plan(r, world, tmp_path / "plan.png", geometry=geometry)  # the polygon drawn
    assert (tmp_path / "plan.png").stat().st_size > 10_000
    bundled = load_planning_map(MAPS / "rug_slot.yml")  # the same C, and a rug, from YAML
    assert bundled.floor.patches[0].polygon == slot.polygon
    r = plan_route(bundled, 8.0, CARPET_GOAL, geometry=geometry, table=table)
    assert r.step_length == pytest.approx(0.04) and len(r.waypoints) == 1


def test_the_doorway_route_keeps_the_footprint_off_the_walls(geometry, table):
    """Through a 0.6 m doorway and a 90° left turn beyond it (3 kg): the
    footprint (the table, the robot's body), sampled every centimetre along
    the path the robot walks, stays off both walls and inside the room, and
    the cart's frame crosses the wall's line within the gap; the goal is
    reached within 1 mm."""
    world = load_planning_map(MAPS / "doorway.yml")
    r = plan_route(world, 3.0, DOOR_GOAL, geometry=geometry, table=table)
    path, poses = _samples(r, geometry)
    outline = geometry.outline()
    a = world.area
    for x, y, yaw in poses:
        c, s = math.cos(yaw), math.sin(yaw)
        px = x + c * outline[:, 0] - s * outline[:, 1]
        py = y + s * outline[:, 0] + c * outline[:, 1]
        assert np.all((px > a.x_min) & (px < a.x_max) & (py > a.y_min) & (py < a.y_max))
        for w in world.obstacles:
            inside = (px > w.x_min) & (px < w.x_max) & (py > w.y_min) & (py < w.y_max)
            assert not np.any(inside), w.name
    cx = poses[:, 0] - geometry.axle_x * np.cos(poses[:, 2])
    cy = poses[:, 1] - geometry.axle_x * np.sin(poses[:, 2])
    k = int(np.argmin(np.abs(cx - 1.05)))
    assert abs(cy[k]) < 0.3
    end = path.arrivals[-1].pose
    assert math.hypot(end[0] - DOOR_GOAL[0], end[1] - DOOR_GOAL[1]) < 1e-3


def _closed_room():
    return PlanningMap(area=Area(-0.5, 2.6, -1.2, 1.8),
                       obstacles=[FloorObstacle(1.0, 1.1, -1.2, 1.8, "wall")])


@pytest.mark.parametrize("world, load, goal, message", [
    (PlanningMap(), 13.0, (2.0, 0.0, 0.0),
     r"^no gait carries 13 kg \(\+0.25 kg margin\) even on the flat floor \(C_rr 0.07\)"),
    (_closed_room(), 2.0, (1.8, 0.0, 0.0), r"^no route reaches the goal \(1.8, 0, 0°\)"),
    (_closed_room(), 2.0, (1.05, 0.0, 0.0), r"^the goal: the robot and cart there touches wall"),
    (PlanningMap(), 2.0, (5.0, 0.0, 0.0), r"^the goal: the robot and cart there leaves the area"),
    (PlanningMap(), -1.0, (2.0, 0.0, 0.0), r"^--load must be >= 0 kg"),
])
def test_errors_are_one_line_and_name_the_cause(geometry, table, world, load, goal, message):
    """A load no gait carries even on the bare floor, a goal behind a closed
    wall, a goal on an obstacle or outside the area, a negative load: one-line
    ValueErrors saying which."""
    with pytest.raises(ValueError, match=message) as e:
        plan_route(world, load, goal, geometry=geometry, table=table)
    assert "\n" not in str(e.value)


def test_a_patch_across_the_room_names_the_patch_and_what_it_carries(geometry, table):
    """A carpet wall to wall between the start and the goal with 9 kg: the
    error names the patch, its C_rr and the most the map carries there
    (8.25 kg with 2 cm steps, by ``max_load``)."""
    world = PlanningMap(area=Area(-0.5, 3.6, -1.5, 1.5))
    world.floor.patches = [FloorPatch(x_min=1.2, x_max=2.0, y_min=-2.0, y_max=2.0,
                                      rolling_coefficient=0.15, name="carpet")]
    most = max(max_load(0.15, 0.0, s, table) for s in (0.02, 0.03, 0.04))
    with pytest.raises(ValueError, match=(
            rf"crosses patch 'carpet' \(C_rr 0.15\), where the map carries at most "
            rf"{most:g} kg \(2 cm steps\)$")):
        plan_route(world, 9.0, (3.0, 0.0, 0.0), geometry=geometry, table=table)


@pytest.mark.parametrize("text, message", [
    ("area: {x_min: 0, x_max: 1, y_min: 0, y_max: 1}\nobstacle: []\n",
     r"unknown key 'obstacle' \(did you mean 'obstacles'\?\)"),
    ("area: {x_min: 1, x_max: 0, y_min: 0, y_max: 1}\n", r"area: need x_min < x_max"),
    ("planner: {headings: 6}\n", r"planner.headings must be 4, 8 or 16, got 6"),
    ("planner: {resolution: 0.105}\n", r"planner.resolution must be a whole number"),
    ("area: [1, 2]\n", r"map.yml: "),
    ("- a\n", r"a map file is a mapping"),
    ("floor: {obstacles: [{x_min: 0, x_max: 1, y_min: 0, y_max: 1}]}\n",
     r"a map's obstacles go in its top-level 'obstacles:'"),
])
def test_map_file_errors(tmp_path, text, message):
    """Bad map files: an unknown key with the closest one, an empty area, bad
    planner settings, a wrong type, not a mapping: one line naming the file."""
    p = tmp_path / "map.yml"
    p.write_text(text)
    with pytest.raises(ValueError, match=message) as e:
        load_planning_map(p)
    assert str(p) in str(e.value) and "\n" not in str(e.value)


def test_cli_plan_writes_a_scenario_that_walks_the_route(tmp_path, capsys):
    """``cartpush-drake plan`` on the doorway: exit 0, ``plan.json``,
    ``plan.png`` and ``route.yaml``; the scenario parses, carries the load from
    0 s, the map's floor with its walls as ``floor.obstacles`` (judged by the
    run's metrics), the planned gait as its step length and route limit,
    and its waypoints reach the goal (by ``routes.cart_path``)."""
    out = tmp_path / "door"
    assert main(["plan", str(MAPS / "doorway.yml"), "--load", "3", "--goal", "1.8", "0.9",
                 "90", "--out", str(out)]) == 0
    d = json.loads((out / "plan.json").read_text())
    assert d["load_kg"] == 3.0 and d["goal_heading_deg"] == 90.0
    assert (out / "plan.png").read_bytes()[:4] == b"\x89PNG"
    sc = load_scenario(out / "route.yaml")
    assert sc.model == "multibody"
    assert [(e.time, e.mass_kg) for e in sc.load.events] == [(0.0, 3.0)]
    assert sc.walk.step_length == pytest.approx(d["step_length_m"])
    assert sc.route.limits.max_step_length == pytest.approx(d["step_length_m"])
    assert [o.name for o in sc.floor.obstacles] == ["wall (right of the door)",
                                                     "wall (left of the door)"]
    path = cart_path(tuple(d["start"]), sc.route, axle_x=planning_geometry(sc).axle_x)
    end = path.arrivals[-1].pose
    assert math.hypot(end[0] - 1.8, end[1] - 0.9) < 1e-3
    assert "planned in" in capsys.readouterr().out


@pytest.mark.parametrize("args, message", [
    (["--load", "3", "--goal", "1.05", "-0.8", "0"], "touches wall (right of the door)"),
    (["--load", "nan", "--goal", "1.8", "0.9", "90"], "--load must be >= 0 kg"),
    (["--load", "3", "--goal", "1.8", "inf", "90"], "--goal needs three finite numbers"),
])
def test_cli_plan_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, args, message):
    """``plan`` with a goal in a wall, a NaN load, an infinite goal: exit
    status 2, one line on stderr, no output directory."""
    out = tmp_path / "p"
    assert main(["plan", str(MAPS / "doorway.yml"), *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err
    assert not out.exists()


def test_cli_plan_missing_map_exits_2(tmp_path, capsys):
    """A map file that does not exist: exit status 2, one line naming it."""
    assert main(["plan", str(tmp_path / "none.yml"), "--load", "1", "--goal", "1", "0", "0",
                 "--out", str(tmp_path / "p")]) == 2
    assert "cannot read map file" in capsys.readouterr().err

