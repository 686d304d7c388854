"""The RouteReplanner with the FootstepPlanner, without physics: a route
planned for 2 kg across the carpet of ``maps/carpet_detour.yml`` and a load
signal that steps to 6.5 kg at 7.4 s. The map (1 kg margin) says the carpet
carries 6.75 − 1 kg with 4 cm steps and 7.25 − 1 kg with 3 cm: 6.5 kg must go
round it. Checked: when the replan happens and where it branches, the
footsteps already lifted unchanged, the new route reaching the goal off the
carpet, the stop on a load no gait carries, and the splice's own rules."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.diagrams.planned_route import planning_geometry, resolve_planned_route
from cartpush_drake.path_planning import load_planning_map
from cartpush_drake.routes import cart_pose_at, splice_route
from cartpush_drake.scenario import load_scenario
from cartpush_drake.systems.footstep_planner import FootstepPlanner
from cartpush_drake.systems.route_replanner import RouteReplanner

LOAD_TIME = 7.4  # [s]
CONFIRM_TIME = 8.15  # the second estimate off by the threshold [s]
CARPET = (1.6, 3.2, -0.3, 0.3)  # the map's carpet: x_min, x_max, y_min, y_max [m]


#: the estimate count: a baseline at 0 s, the 2 kg at 2.4 s, the new load at 7.4 s and 8.15 s
COUNTS = ([0.0, 2.4, LOAD_TIME, CONFIRM_TIME, 200.0], [1.0, 2.0, 3.0, 4.0, 4.0])


def _run(load_after: float, t_end: float = 16.0, counting: bool = True, load=None):
    """The planner and the replanner of ``route_planned`` fed a load estimate
    (default: 2 kg, then ``load_after`` from 7.4 s; or ``load`` = (times,
    values)) and the count :data:`COUNTS` (``counting``; else held at 1)."""
    scenario = resolve_planned_route(load_scenario("route_planned"))
    geometry = planning_geometry(scenario)
    request = scenario.route.plan
    builder = DiagramBuilder()
    planner = builder.AddSystem(FootstepPlanner(
        scenario.walk, scenario.duration, route=scenario.route,
        cart_offset=geometry.cart_offset, axle_x=geometry.axle_x))
    replanner = builder.AddSystem(RouteReplanner(
        request, load_planning_map(request.map), geometry, request.load_kg, 0.01))
    knots, values = load or ([0.0, LOAD_TIME, 200.0], [2.0, load_after, load_after])
    source = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(
        knots, np.array([values]))))
    builder.Connect(source.get_output_port(), replanner.load_input)
    if counting:
        counter = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(
            COUNTS[0], np.array([COUNTS[1]]))))
    else:
        counter = builder.AddSystem(ConstantVectorSource([1.0]))
    builder.Connect(counter.get_output_port(), replanner.estimate_count_input)
    builder.Connect(planner.route_plan_output, replanner.route_plan_input)
    builder.Connect(replanner.route_command_output, planner.route_command_input)
    sim = Simulator(builder.Build())
    sim.AdvanceTo(t_end)
    ctx = sim.get_context()
    return (planner, planner.route_plan_in(planner.GetMyContextFromRoot(ctx)),
            replanner.command(replanner.GetMyContextFromRoot(ctx)), scenario)


@pytest.fixture(scope="module")
def heavier():
    return _run(6.5)


def _on_carpet(x, y):
    return CARPET[0] <= x <= CARPET[1] and CARPET[2] <= y <= CARPET[3]


def test_the_first_plan_crosses_the_carpet_with_4cm_steps():
    """For the 2 kg it is told, the robot plans the straight way (one
    waypoint, 3.898 m: from C's start at 0.3016 m to the goal at 4.2 m) with
    4 cm steps."""
    scenario = resolve_planned_route(load_scenario("route_planned"))
    assert len(scenario.route.waypoints) == 1
    assert scenario.route.waypoints[0].forward == pytest.approx(
        4.2 - planning_geometry(scenario).cart_offset, abs=1e-9)
    assert scenario.walk.step_length == 0.04
    assert scenario.floor.patches[0].rolling_coefficient == 0.15


def test_one_replan_at_the_second_estimate_two_steps_ahead(heavier):
    """One replan, at the second published estimate off the planned 2 kg by
    the 1 kg threshold (8.15 s, or the tick after: the hold's edge), for
    6.5 kg, keeping every footstep that lifts before it + 2 × 0.75 s."""
    _, rp, command, _ = heavier
    assert command.revision == 1 and not command.infeasible
    assert command.load_kg == 6.5
    assert CONFIRM_TIME <= command.time_s <= CONFIRM_TIME + 0.011
    lifts = [fs.t_lift for fs in rp.footsteps]
    assert lifts[command.keep] > command.time_s + 1.5
    assert lifts[command.keep - 1] <= command.time_s + 1.5


def test_the_walked_footsteps_are_kept_exactly(heavier):
    """Every footstep up to the branch equals the first plan's, field by
    field; the plans differ after it (the new one starts with the planner's
    0.2 m lead-in straight ahead, then turns)."""
    planner, rp, command, _ = heavier
    first = planner.route_plan
    assert rp.footsteps[:command.keep] == first.footsteps[:command.keep]
    assert rp.footsteps != first.footsteps


def test_the_new_route_goes_round_the_carpet_to_the_goal(heavier):
    """After the branch no wheel of the cart (±0.12 m along, ±0.10 m across
    C's axle frame) and no footstep is on the carpet; the route ends with C
    on the goal (4.2, 0, 0°) within 1e-9 m and 1e-9 rad, with 4 cm steps."""
    _, rp, command, scenario = heavier
    assert command.walk.step_length == 0.04
    g = planning_geometry(scenario)
    s_b = rp.footsteps[command.keep - 1].s
    for s in np.arange(s_b, rp.path.length, 0.01):
        x, y, yaw = rp.path.point(s)
        for bx, by in g.wheels():
            c, sn = math.cos(yaw), math.sin(yaw)
            assert not _on_carpet(x + c * bx - sn * by, y + sn * bx + c * by), s
    assert not any(_on_carpet(fs.x, fs.y) for fs in rp.footsteps)
    x, y, yaw = cart_pose_at(rp.path, rp.path.length)
    assert math.hypot(x - 4.2, y) < 1e-9 and abs(yaw) < 1e-9
    assert max(abs(fs.y) for fs in rp.footsteps) > 0.3  # it did go round


def test_a_load_no_gait_carries_stops_the_walk_at_the_branch():
    """20 kg (the map: at least 12 kg on the bare floor, minus 1 kg of
    margin): the replan finds no route, ``infeasible`` is set, and the walk
    ends with the feet together where footstep ``keep − 1`` landed: one more
    footstep (the closing one, beside it)."""
    _, rp, command, _ = _run(20.0, t_end=12.0)  # replanned at 8.15 s
    assert command.infeasible and command.revision == 1
    assert "no gait carries 20 kg" in command.message
    assert rp.n_steps == command.keep + 1
    assert rp.footsteps[-1].s == rp.footsteps[-2].s == rp.path.length


def test_no_replan_before_the_first_estimate():
    """With ``estimate_count`` held at its first value (1: a baseline
    published at the start) the load signal is the scheduler's prior, not an
    estimate: nothing is replanned, though it jumps by 4.5 kg."""
    _, _, command, _ = _run(6.5, t_end=9.0, counting=False)
    assert command.revision == 0


def test_one_estimate_off_does_not_replan():
    """Only one published estimate (at 7.4 s) off by the threshold, the next
    (8.15 s) back within it: no replan (``replan_confirm`` 2)."""
    _, _, command, _ = _run(0.0, t_end=12.0, load=(COUNTS[0], [2.0, 2.0, 6.5, 2.3, 2.3]))
    assert command.revision == 0


def test_splice_rejects_a_tail_away_from_the_branch(heavier):
    """A tail that does not start at the branch pose is a one-line error."""
    planner, _, command, _ = heavier
    tail = list(command.tail)
    moved = [tail[0].__class__(0.0, tail[0].length, tail[0].x0 + 0.01, tail[0].y0,
                               tail[0].yaw0, tail[0].curvature)] + tail[1:]
    with pytest.raises(ValueError, match="does not start at the branch pose"):
        splice_route(planner.route_plan, command.keep, moved)


def test_the_map_file_is_bundled():
    """The bundled map has its carpet where this test assumes it."""
    world = load_planning_map(DIAGRAMS_DIR / "maps" / "carpet_detour.yml")
    p = world.floor.patches[0]
    assert (p.x_min, p.x_max, p.y_min, p.y_max) == CARPET
    assert world.planner.margin_kg == 1.0
