"""The obstacle metrics (``floor.obstacles``): the footprint's clearance to a
wall against hand computations, a touch as a failure, and the scenario's
checks of an obstacle."""

import numpy as np
import pytest

from cartpush_drake.evaluation.metrics import obstacle_metrics
from cartpush_drake.robots.floor import FloorObstacle
from cartpush_drake.scenario import ScenarioError, parse_scenario

TABLE = (0.32, 0.24)
ROBOT = (0.06, 0.10, 0.15)


def _track():
    """The cart frame from x 0.3 to 1.3 m along y = 0, heading 0, the robot's
    feet 0.3 m behind it (±0.05 m across), 10 ms samples."""
    t = np.arange(0.0, 10.0, 0.01)
    x = 0.3 + 0.1 * t
    pose = np.stack([x, np.zeros_like(t), np.zeros_like(t)])
    mid = x - 0.3
    feet = np.stack([mid, np.full_like(t, 0.05), np.zeros_like(t),
                     mid, np.full_like(t, -0.05), np.zeros_like(t)])
    return t, pose, feet


def test_clearance_is_the_nearest_footprint_edge():
    """A wall from y = 0.2 m beside the track: the table's edge passes at
    0.12 m (0.08 m off), the robot's box at 0.15 m (0.05 m off, the nearer):
    clearance 0.05 m, no contact."""
    t, pose, feet = _track()
    wall = FloorObstacle(x_min=0.5, x_max=0.6, y_min=0.2, y_max=0.3, name="wall")
    m = obstacle_metrics(t, pose, feet, [wall], table=TABLE, robot=ROBOT)
    assert m["obstacle_clearance_min_m"] == pytest.approx(0.05, abs=1e-9)
    assert m["obstacle_contact"] is False and m["obstacle_contact_time_s"] is None


def test_a_wall_across_the_footprint_is_a_contact():
    """A wall from y = 0.1 m: the robot's box edge (y = 0.15) runs 0.05 m deep
    into it once the box reaches it: clearance −0.05 m, a contact named by
    the wall, first when the table's front edge (x + 0.16) reaches x = 0.5,
    at t = (0.5 − 0.16 − 0.3) / 0.1 = 0.4 s (the samples every 50 ms)."""
    t, pose, feet = _track()
    wall = FloorObstacle(x_min=0.5, x_max=0.6, y_min=0.1, y_max=0.3, name="shelf")
    m = obstacle_metrics(t, pose, feet, [wall], table=TABLE, robot=ROBOT)
    assert m["obstacle_clearance_min_m"] == pytest.approx(-0.05, abs=1e-9)
    assert m["obstacle_contact"] is True and m["obstacle_contact_name"] == "shelf"
    assert m["obstacle_contact_time_s"] == pytest.approx(0.45, abs=0.051)


def test_an_empty_obstacle_is_a_one_line_scenario_error():
    """An obstacle with x_min > x_max or no height: one line naming it."""
    for bad, why in (("{x_min: 1.0, x_max: 0.5, y_min: 0, y_max: 1}", "x_min < x_max"),
                     ("{x_min: 1.0, x_max: 1.5, y_min: 0, y_max: 1, height: 0}", "height > 0")):
        with pytest.raises(ScenarioError, match=rf"floor.obstacles\[0\]: need {why}"):
            parse_scenario(f"base: route_locomanip\nfloor: {{obstacles: [{bad}]}}\n")
