"""The route metrics of a run, on a synthetic cart trajectory checked by
hand: the time a goal is reached (5 cm / 3°), the final errors against the
last goal, the largest distance from the planned path, and a goal not
reached (the route not completed)."""

import math

import numpy as np
import pytest

from cartpush_drake.evaluation.metrics import path_distance, route_metrics
from cartpush_drake.gait import WalkConfig
from cartpush_drake.routes import RouteConfig, Waypoint, cart_path, footsteps_along


def _route(waypoints):
    path = cart_path((0.3, 0.0, 0.0), RouteConfig(waypoints=waypoints), axle_x=0.0)
    return footsteps_along(path, WalkConfig(step_length=0.03), 0.3)


def _trajectory():
    """C from (0.3, 0.004) to (0.6, 0.004) at 0.03 m/s over 10 s, yaw 0.02 rad."""
    t = np.linspace(0.0, 10.0, 1001)
    pose = np.stack([0.3 + 0.03 * t, np.full_like(t, 0.004), np.full_like(t, 0.02)])
    return t, pose


def test_a_goal_reached_and_the_final_errors_by_hand():
    """One goal 0.3 m ahead, (0.6, 0, 0): within 5 cm from
    t = (0.3 − sqrt(0.05² − 0.004²))/0.03 = 8.3387 s, so the first sample
    at 8.34 s; at the end 4 mm and 0.02 rad = 1.146° off; the path (y = 0
    from x = 0.3 to 0.6) 4 mm away throughout (sampled every mm: at most
    sqrt(4² + 0.5²) mm)."""
    t, pose = _trajectory()
    m = route_metrics(t, pose, _route([Waypoint(forward=0.3)]))
    assert m["route_completed"] is True
    assert m["route_time_s"] == pytest.approx(8.34, abs=1e-9)
    assert m["waypoints"][0]["reached_time_s"] == m["route_time_s"]
    d = math.hypot(0.3 - 0.03 * 8.34, 0.004)
    assert m["waypoints"][0]["position_error_m"] == pytest.approx(d, abs=1e-12)
    assert m["waypoints"][0]["heading_error_deg"] == pytest.approx(math.degrees(0.02))
    assert m["cart_goal_position_error_m"] == pytest.approx(0.004, abs=1e-12)
    assert m["cart_goal_heading_error_deg"] == pytest.approx(1.1459156, abs=1e-6)
    assert 0.004 <= m["cart_path_error_max_m"] <= math.hypot(0.004, 0.0005) + 1e-12


def test_a_goal_not_reached():
    """Two goals, the second 0.2 m further and turned 90° left: the cart
    stops at the first, so the second is not reached: the route is not
    completed, its time None, the second goal's errors at C's closest
    approach, and the final errors against the second goal."""
    t, pose = _trajectory()
    rp = _route([Waypoint(forward=0.3), Waypoint(forward=0.2, left=0.2, turn_deg=90.0)])
    m = route_metrics(t, pose, rp)
    assert m["route_completed"] is False and m["route_time_s"] is None
    assert m["waypoints"][0]["reached_time_s"] == pytest.approx(8.34, abs=1e-9)
    second = m["waypoints"][1]
    assert second["reached_time_s"] is None
    # goal 2 at (0.8, 0.2, 90°): the closest sample is the last, (0.6, 0.004)
    d = math.hypot(0.2, 0.196)
    assert second["position_error_m"] == pytest.approx(d, abs=1e-12)
    assert second["heading_error_deg"] == pytest.approx(90.0 - math.degrees(0.02))
    assert m["cart_goal_position_error_m"] == pytest.approx(d, abs=1e-12)


def test_path_distance_of_points_off_an_arc():
    """Points 5 mm off the planned straight and beyond its start: their
    distances by hand (the start point is the nearest beyond the start)."""
    path = _route([Waypoint(forward=0.3)]).path
    xy = np.array([[0.45, 0.25], [0.005, 0.0]])
    np.testing.assert_allclose(path_distance(path, xy), [0.005, 0.05], atol=1e-9)


def test_walked_distance_on_a_route_is_the_path_not_its_x():
    """On a route's plan the walked distance is the mid-feet polyline through
    the step boundaries: feet following a quarter circle of radius 0.5 m
    (sampled at 1 kHz, the plan's boundaries among the samples) walk
    π/4 m to 0.5 %, while their x displacement is only 0.5 m; on a straight
    plan it stays the x displacement."""
    from cartpush_drake.evaluation.metrics import walked_distance
    from cartpush_drake.gait import FootstepPlan
    from cartpush_drake.scenario import parse_scenario
    from cartpush_drake.systems.footstep_planner import FootstepPlanner

    s = parse_scenario("duration: 40.0\nroute: {velocity: [{time: 0.0, forward: 0.03, "
                       "turn_deg_s: 3.0}]}")
    plan = FootstepPlanner(s.walk, s.duration, route=s.route, cart_offset=0.2,
                           axle_x=-0.12).initial_plan
    bounds = plan.step_boundaries()
    t = np.linspace(0.0, bounds[-1], 40001)
    phi = 0.5 * np.pi * t / t[-1]  # a quarter circle over the run
    mid = np.stack([0.5 * np.sin(phi), 0.5 * (1.0 - np.cos(phi))])
    feet = np.concatenate([mid, np.zeros((1, len(t))), mid, np.zeros((1, len(t)))])
    assert walked_distance(t, feet, plan) == pytest.approx(np.pi / 4, rel=5e-3)
    straight = FootstepPlan(WalkConfig(), 12.0)
    assert walked_distance(t, feet, straight) == pytest.approx(0.5, abs=1e-12)
