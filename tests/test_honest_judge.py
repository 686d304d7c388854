"""The judge of a run: the true centre of pressure, its margin, failures and false triggers."""

import dataclasses as dc

import numpy as np
import pytest

from cartpush_drake.evaluation.metrics import (
    COP_OUTSIDE_M,
    cop_margin_metrics,
    event_metrics,
)
from cartpush_drake.gait import FootstepPlan
from cartpush_drake.robots.nao import convex_hull
from cartpush_drake.scenario import load_scenario
from cartpush_drake.simulation import simulate
from cartpush_drake.systems.contact_cop import _distance_to_boundary, hull_margin


def test_hull_margin_against_hand_computed_distances():
    """Inside a 0.1 × 0.04 m rectangle the margin is the distance to the
    nearest side; outside it is minus the distance to the rectangle; on a
    segment (a foot on an edge) it is 0 on it and minus the distance off it."""
    rect = np.array([[0, 0], [0.1, 0], [0.1, 0.04], [0, 0.04], [0.05, 0.02]])
    assert hull_margin((0.05, 0.02), rect) == pytest.approx(0.02)
    assert hull_margin((0.09, 0.02), rect) == pytest.approx(0.01)
    assert hull_margin((0.13, 0.08), rect) == pytest.approx(-0.05)  # 3-4-5 to the corner
    seg = np.array([[0.07, -0.02], [0.07, 0.03]])
    assert hull_margin((0.07, 0.0), seg) == pytest.approx(0.0, abs=1e-15)
    assert hull_margin((0.075, 0.0), seg) == pytest.approx(-0.005)
    assert hull_margin((0.0, 0.0), np.array([[0.0, 0.003]])) == pytest.approx(-0.003)


def _hull_margin_vectorised(point, points):
    """The numpy form hull_margin had before its plain-float rewrite."""
    p = np.asarray(point, dtype=float)
    points = np.unique(np.asarray(points, dtype=float).reshape(-1, 2), axis=0)
    hull = convex_hull(points) if len(points) > 2 else points
    if len(hull) >= 3:
        a, b = hull, np.roll(hull, -1, axis=0)
        e = b - a
        n = np.stack([-e[:, 1], e[:, 0]], axis=1) / np.linalg.norm(e, axis=1)[:, None]
        inside = float(np.min(np.sum((p[None, :] - a) * n, axis=1)))
        if inside >= 0.0:
            return inside
        return -_distance_to_boundary(p, hull)
    if len(hull) == 0:
        return -1.0
    return -_distance_to_boundary(p, hull)


def test_hull_margin_equals_the_vectorised_form_bit_for_bit():
    """On 2000 random site sets like the feet's (4 or 8 sites of two
    10 × 5 cm soles, with repeated sites, collinear pairs, single points) and
    CoPs inside and outside, hull_margin returns exactly the vectorised
    form's value."""
    rng = np.random.default_rng(11)
    corners = np.array([[-0.03, -0.02], [0.07, -0.02], [0.07, 0.03], [-0.03, 0.03]])
    for i in range(2000):
        feet = [corners + rng.normal(0.0, [0.05, 0.05]) + rng.normal(0.0, 1e-3, (4, 2))
                for _ in range(1 + i % 2)]
        sites = np.concatenate(feet)
        kind = i % 5
        if kind == 1:
            sites[1] = sites[0]  # a repeated site
        elif kind == 2:
            sites = sites[:2]  # a segment
        elif kind == 3:
            sites = sites[:1]  # a point
        cop = sites.mean(axis=0) + rng.normal(0.0, 0.03, 2)
        assert hull_margin(cop, sites) == _hull_margin_vectorised(cop, sites)
    assert hull_margin((0.0, 0.0), np.zeros((0, 2))) == -1.0


def test_cop_margin_metrics_find_the_minimum_and_the_longest_stretch():
    """The minimum after the 1 s settle, and the longest stretches outside
    (below −0.1 mm) and on the edge (below 1 mm) counted in ticks of 10 ms."""
    t = np.arange(1, 401) * 0.01
    m = np.full(400, 0.02)
    m[50:60] = -0.5  # before the settle: ignored
    m[200:203] = COP_OUTSIDE_M * 2  # 3 ticks outside
    m[300:307] = 0.0005  # 7 ticks on the edge
    out = cop_margin_metrics(t, m)
    assert out["cop_margin_min_m"] == pytest.approx(2 * COP_OUTSIDE_M)
    assert out["cop_margin_min_time_s"] == pytest.approx(2.01)
    assert out["cop_outside_longest_s"] == pytest.approx(0.03)
    assert out["cop_edge_longest_s"] == pytest.approx(0.07)
    assert out["cop_margin_min_m"] is not None
    assert cop_margin_metrics(t, m, t_end=2.0)["cop_outside_longest_s"] == 0.0


@pytest.fixture(scope="module")
def ideal_walk():
    """4 s of the empty-cart walk with ideal sensors (spheres as the soles)."""
    s = load_scenario("walk_empty_cart.yaml")
    s.sensors = dc.replace(s.sensors, fsr=dc.replace(s.sensors.fsr, noise_std=0.0,
                                                     bias=[], quantization=0.0))
    s.sensors.tare.enabled = False
    s.duration = 4.0

    def probes(builder, measured, stack):  # the FSR model's world ZMP (evaluation)
        return {"fsr_world_zmp": builder.GetSubsystemByName("fsr_sensors").zmp_port}

    return simulate(s, probes=probes)


def test_true_cop_is_the_fsr_zmp_of_ideal_sphere_sensors(ideal_walk):
    """With ideal FSRs whose spheres are the soles' only contacts, the FSR
    model's world ZMP (FsrSensors, contact forces of the FSR geometries, at
    the true contact points) and the judge's
    CoP (ContactCop, feet–floor contacts) are two computations of one
    quantity: they agree to 1e-9 m at every tick after the first."""
    s = ideal_walk.series
    k = s["t"] > 0.05
    assert np.max(np.abs(s["cop_true"][:, k] - s["fsr_world_zmp"][:, k])) < 1e-9
    # and the weight the floor carries is the robot's and the hands' share
    assert 40.0 < float(np.median(s["cop_normal_force"][k])) < 70.0


def test_the_walk_reports_its_true_margin(ideal_walk):
    """The run reports the true CoP's margin inside the contact spheres'
    polygon: positive at the median (a walk, not a fall), at most the half
    width of the FSR rectangle in single support (about 25 mm), and the
    flag ``success`` of a run that did not fall."""
    m, s = ideal_walk.metrics, ideal_walk.series
    assert m["success"] is True and m["fell"] is False
    k = s["t"] > 1.0
    assert 0.005 < float(np.median(s["cop_margin"][k])) < 0.04
    assert m["cop_margin_min_m"] <= float(np.median(s["cop_margin"][k]))
    assert m["cop_outside_longest_s"] <= 0.05


def _series(plan, t, estimate, change_count=None, target=None, count=None):
    n = len(t)
    out = {"t": t, "deviation": np.zeros((2, n)), "mass_estimate": estimate,
           "target_mass": estimate if target is None else target}
    if change_count is not None:
        out["change_count"] = change_count
    if count is not None:
        out["estimate_count"] = count
    return out


def test_false_triggers_count_wrong_signs_and_unexplained_retargets():
    """A detection that moves the estimate against the event's sign is a
    false trigger (and the right-signed detection after it is credited);
    a re-target long after any event is a false trigger; the first published
    estimate and its time are reported."""
    s = load_scenario("events/load_at_3s.yaml")
    s.duration = 20.0
    plan = FootstepPlan(s.walk, s.duration)
    t = np.round(np.arange(1, 2001) * 0.01, 10)
    est = np.zeros(2000)
    cc = np.zeros(2000)
    cnt = np.zeros(2000)
    # 3.6 s: a detection that lowers the estimate (wrong sign for a load put on)
    est[359:] = -1.0
    cc[359:] = 1
    cnt[359:] = 1
    # 4.4 s: the right detection, 2.0 kg first, refined to 5.0 kg at 7.4 s
    est[439:] = 2.0
    cc[439:] = 2
    cnt[439:] = 2
    est[739:] = 5.0
    cnt[739:] = 3
    target = est.copy()
    target[1799:] = 6.0  # 18 s: a re-target nothing explains
    out = event_metrics(s, plan, _series(plan, t, est, cc, target, cnt))
    e = out["events"][0]
    assert e["detection_time_s"] == pytest.approx(4.4)
    assert out["wrong_sign_detection_times_s"] == [pytest.approx(3.6)]
    assert out["false_trigger_times_s"] == [pytest.approx(3.6), pytest.approx(18.0)]
    assert out["false_triggers"] == 2
    assert e["first_estimate_kg"] == pytest.approx(-1.0)
    assert e["first_estimate_time_s"] == pytest.approx(3.6)
    assert e["estimate_kg"] == pytest.approx(5.0)


def test_windows_mode_retarget_without_an_event_is_a_false_trigger():
    """Without a change detector (windows mode) a re-target with no load
    event before it counts as a false trigger."""
    s = load_scenario("walk_empty_cart.yaml")
    s.duration = 10.0
    plan = FootstepPlan(s.walk, s.duration)
    t = np.round(np.arange(1, 1001) * 0.01, 10)
    est = np.zeros(1000)
    est[599:] = 1.3
    out = event_metrics(s, plan, _series(plan, t, est))
    assert out["false_triggers"] == 1
    assert out["false_trigger_times_s"] == [pytest.approx(6.0)]
