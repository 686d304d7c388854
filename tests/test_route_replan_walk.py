"""A route the robot plans itself, replanned in full physics: the first 6 s of
``route_planned_lighter`` (the robot told 6.5 kg, so it plans the way round
the carpet; the cart carries 2 kg). The change estimator publishes its first
estimates during the first steps; the replanner, reading only the estimator's
outputs (realistic sensors, the default robot side), plans again once, at the
second estimate off the told load by the threshold, for it, and the route in
force is the short way: one straight to the goal with 4 cm steps. The
footsteps walked before the replan are the first plan's."""

import dataclasses as dc

import numpy as np
import pytest

from cartpush_drake.diagrams.planned_route import resolve_planned_route
from cartpush_drake.routes import cart_path, footsteps_along
from cartpush_drake.scenario import load_scenario
from cartpush_drake.simulation import simulate


@pytest.fixture(scope="module")
def early():
    sc = load_scenario("route_planned_lighter")
    return sc, simulate(dc.replace(sc, duration=6.0))


def test_one_replan_at_the_second_estimate_for_it(early):
    """One replan, at the tick of the second published estimate (both more
    than the 1 kg threshold below the told 6.5 kg; between 1.65 and 6 s), for
    the estimate then published (within 0.3 kg of the 2 kg on the cart); no
    route was infeasible."""
    _, r = early
    s = r.series
    t = np.asarray(s["t"])
    replans = np.ravel(s["replans"])
    count = np.ravel(s["estimate_count"])
    assert replans[-1] == 1
    i = int(np.argmax(replans > 0))
    second = int(np.argmax(count > count[0] + 1))
    assert 1.65 < t[i] < 6.0 and i - second in (0, 1)
    assert np.ravel(s["planned_load"])[-1] == pytest.approx(
        np.ravel(s["mass_estimate"])[second], abs=1e-12)
    assert abs(np.ravel(s["planned_load"])[-1] - 2.0) < 0.3
    assert np.ravel(s["route_infeasible"])[-1] == 0.0


def test_the_route_in_force_is_the_short_way(early):
    """The first plan (for 6.5 kg) turns off the straight (a path of several
    segments with arcs); the route in force at the end runs straight to the
    goal: no arc after the branch, C's last goal at (4.2, 0, 0°) within 1e-9,
    4 cm steps; the footsteps before the branch are the first plan's."""
    sc, r = early
    first = resolve_planned_route(sc)
    assert len(first.route.waypoints) > 1
    rp = r.route_plan
    assert all(seg.curvature == 0.0 for seg in rp.path.segments)
    x, y, yaw = rp.path.arrivals[-1].pose
    assert abs(x - 4.2) < 1e-9 and abs(y) < 1e-9 and abs(yaw) < 1e-9
    assert rp.walk.step_length == 0.04
    before = footsteps_along(cart_path((rp.cart_offset, 0.0, 0.0), first.route,
                                       axle_x=rp.path.axle_x), first.walk, rp.cart_offset)
    t_replan = float(np.asarray(r.series["t"])[int(np.argmax(np.ravel(r.series["replans"]) > 0))])
    kept = [fs for fs in before.footsteps if fs.t_lift <= t_replan + 1.5]
    assert kept and rp.footsteps[:len(kept)] == kept[:len(kept)]
