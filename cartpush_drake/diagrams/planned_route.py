"""A route the robot plans itself (``route.plan``): planned before the walk on
the floor map, and again during it when the estimated load changes.

:func:`resolve_planned_route` plans the route for the load the robot is told
(``route.plan.load_kg``) with :func:`~cartpush_drake.path_planning.plan_route`
and writes it into the scenario as the ``route:`` waypoints, the gait's step
length (``walk.step_length``, ``route.limits.max_step_length``) and the arcs'
radius (``route.limits.min_turn_radius``): the footstep planner walks it as
any waypoint route. A scenario whose ``floor:`` is the default takes the
map's floor, patches and obstacles (the map is the floor the user describes;
a scenario may give the plant another floor, e.g. a patch the map does not
know). :func:`add_route_replanner` adds the
:class:`~cartpush_drake.systems.route_replanner.RouteReplanner` that plans
again when the load the controller acts on changes.
"""

from __future__ import annotations

import dataclasses as dc

from pydrake.systems.framework import DiagramBuilder, OutputPort

from cartpush_drake.path_planning import Geometry, load_planning_map, plan_route
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.floor import FloorConfig
from cartpush_drake.scenario import Scenario, ScenarioError
from cartpush_drake.systems.footstep_planner import FootstepPlanner
from cartpush_drake.systems.route_replanner import RouteReplanner


def route_cart_offset(scenario: Scenario) -> float:
    """The cart frame C's distance ahead of the robot's mid-feet point at the
    arm pose, the torso above the feet [m] (a route's ``cart_offset``; the
    torso's start shift of the whole-body CoM fit, millimetres, is left out)."""
    mb = scenario.multibody
    p_l, p_r = nao_model.hand_points_at_pose(
        shoulder_pitch=mb.shoulder_pitch, shoulder_roll=mb.shoulder_roll,
        elbow_yaw=mb.elbow_yaw, elbow_roll=mb.elbow_roll)
    return float(0.5 * (p_l[0] + p_r[0]) - scenario.cart.handle_offset_x)


def route_axle_x(scenario: Scenario) -> float:
    """The chassis-x of the point a route steers [m]: the axle at the handle
    (−wheelbase/2), the fixed one when the far axle has swivel casters
    (``plant.cart.casters``). The plan is the same with four fixed wheels
    (the default cart), which then skid in every turn: the route is the
    robot's, the casters are the plant's."""
    return -0.5 * scenario.cart.wheelbase


def planning_geometry(scenario: Scenario) -> Geometry:
    """The robot and cart of a multibody ``scenario`` as the planner sees them."""
    cart = scenario.cart
    limits = scenario.route.limits if scenario.route is not None else Geometry().limits
    return Geometry(cart_offset=route_cart_offset(scenario), axle_x=route_axle_x(scenario),
                    wheelbase=cart.wheelbase, track=cart.track,
                    table=(float(cart.table_size[0]), float(cart.table_size[1])),
                    walk=scenario.walk, limits=limits)


def resolve_planned_route(scenario: Scenario) -> Scenario:
    """``scenario`` with its ``route.plan`` planned (see the module doc); the
    scenario itself when it has no plan or its waypoints are already there
    (a run's resolved ``scenario.yaml`` loaded again).

    Raises:
        ScenarioError: one line: a bad map, or a goal no route carries the
            load to (the planner's reason).
    """
    route = scenario.route
    if route is None or route.plan is None or route.waypoints:
        return scenario
    request = route.plan
    try:
        world = load_planning_map(request.map)
        planned = plan_route(world, request.load_kg, request.goal,
                             geometry=planning_geometry(scenario))
    except ValueError as e:
        raise ScenarioError(f"route.plan: {e}") from None
    limits = dc.replace(route.limits, max_step_length=planned.step_length,
                        min_turn_radius=planned.turn_radius)
    out = dc.replace(scenario, route=dc.replace(route, waypoints=planned.waypoints,
                                                limits=limits),
                     walk=dc.replace(scenario.walk, step_length=planned.step_length))
    if scenario.floor == FloorConfig():
        out.floor = dc.replace(world.floor, obstacles=list(world.obstacles))
    return out


def add_route_replanner(builder: DiagramBuilder, scenario: Scenario, planner: FootstepPlanner,
                        mass_estimate: OutputPort, estimate_count: OutputPort,
                        period: float) -> RouteReplanner | None:
    """Adds the :class:`~cartpush_drake.systems.route_replanner.RouteReplanner`
    (named ``route_replanner``) of a planned route with ``route.plan.replan``
    (None otherwise): the estimator's published ``mass_estimate`` and its
    ``estimate_count`` (published together) and the planner's route plan into
    it, its route command into the planner."""
    route = scenario.route
    if route is None or route.plan is None or not route.plan.replan:
        return None
    request = route.plan
    try:
        world = load_planning_map(request.map)
    except ValueError as e:
        raise ScenarioError(f"route.plan: {e}") from None
    replanner = builder.AddNamedSystem("route_replanner", RouteReplanner(
        request, world, planning_geometry(scenario), request.load_kg, period))
    builder.Connect(mass_estimate, replanner.load_input)
    builder.Connect(estimate_count, replanner.estimate_count_input)
    builder.Connect(planner.route_plan_output, replanner.route_plan_input)
    builder.Connect(replanner.route_command_output, planner.route_command_input)
    return replanner
