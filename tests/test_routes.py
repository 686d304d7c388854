"""The cart's routes (cartpush_drake.routes): goal poses reached exactly by
Dubins paths of the fixed axle's midpoint, the velocity commands integrated as
a unicycle, the footsteps along the robot's mid-feet path within the step
limits and timed as gait.FootstepPlan (a straight route is FootstepPlan
itself), and one-line errors for bad routes.

The expected numbers are computed here independently of the module: goal
poses by composing 2-D rotation matrices, arc centres from the segment's start
pose, the feet from the cart pose shifted back by the cart offset, the step
limits from consecutive footsteps."""

import dataclasses as dc
import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from cartpush_drake import routes as R
from cartpush_drake.gait import FootstepPlan, WalkConfig

ROOT = Path(__file__).resolve().parents[1]
WALK = WalkConfig()
#: Mid-feet point to the cart frame C [m]: 0.20 m handle offset + a hand reach.
CART_OFFSET = 0.32
START = (CART_OFFSET, 0.0, 0.0)  # C's start pose: the feet start at x = 0
LIMITS = R.RouteLimits()
T, DS = WALK.step_period, WALK.double_support
SS = T - DS


def _route(*goals) -> R.RouteConfig:
    return R.RouteConfig(waypoints=[R.Waypoint(*g) for g in goals])


#: The LocomanipController-style route scaled to the NAO, a 1 m square and an S-curve.
ROUTES = {
    "locomanip": _route((0.6, 0.0, 0.0), (0.3, -0.1, -30.0), (0.6, 0.0, 0.0)),
    "square": _route(*[(1.0, 0.0, 90.0)] * 4),
    "s_curve": _route((0.6, 0.3, 0.0), (0.6, -0.3, 0.0)),
    "sideways": _route((0.0, 0.3, 0.0)),
}


def _goal_poses(start, route: R.RouteConfig) -> list[np.ndarray]:
    """The goals of C as 3×3 homogeneous transforms, composed independently."""
    def tf(x, y, yaw):
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]])
    out, X = [], tf(*start)
    for w in route.waypoints:
        X = X @ tf(w.forward, w.left, math.radians(w.turn_deg))
        out.append(X)
    return out


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _feet_from_cart(path, s: float) -> dict[str, np.ndarray]:
    """Ankle poses at arc length s: C's pose shifted back by CART_OFFSET along the
    heading, ±foot_width/2 across it."""
    x, y, yaw = R.cart_pose_at(path, s)
    h, n = np.array([math.cos(yaw), math.sin(yaw)]), np.array([-math.sin(yaw), math.cos(yaw)])
    m = np.array([x, y]) - CART_OFFSET * h
    half = WALK.foot_width / 2
    return {"L": np.r_[m + half * n, yaw], "R": np.r_[m - half * n, yaw]}


def _step_measures(plan: R.RoutePlan):
    """(advance, turn, separation) of every footstep against its stance foot,
    from the footstep list alone."""
    feet = {k: np.asarray(v) for k, v in plan.initial_feet.items()}
    out = []
    for fs in plan.footsteps:
        other = "R" if fs.side == "L" else "L"
        st = feet[other]
        h = np.array([math.cos(st[2]), math.sin(st[2])])
        n = np.array([-h[1], h[0]])
        sign = 1.0 if fs.side == "L" else -1.0
        beside = st[:2] + sign * WALK.foot_width * n
        land = np.array([fs.x, fs.y])
        out.append((float(np.linalg.norm(land - beside)), abs(fs.yaw - st[2]),
                    float(sign * n @ (land - st[:2]))))
        feet[fs.side] = np.array([fs.x, fs.y, fs.yaw])
    return np.array(out)


# ---- the straight route is FootstepPlan ------------------------------------------


@pytest.mark.parametrize("distance", [0.6, 0.28, 1.0])
def test_a_straight_route_is_the_footstep_plan(distance):
    """One waypoint `forward: D` (D a whole number of 0.04 m steps) gives exactly
    FootstepPlan(walk with n_steps = D/0.04 + 1): the same count, and every
    footstep's side, x, y, t_lift, t_land equal (==, not approximately), yaw 0;
    the walk ends at the same time and the initial feet are FootstepPlan's."""
    path = R.cart_path(START, _route((distance, 0.0, 0.0)), LIMITS)
    plan = R.footsteps_along(path, WALK, CART_OFFSET)
    n = R.steps_for_distance(distance, WALK.step_length)
    assert n == round(distance / 0.04) + 1
    ref = FootstepPlan(dc.replace(WALK, n_steps=n), duration=10.0)
    assert plan.n_steps == len(ref.footsteps) == n
    for ours, theirs in zip(plan.footsteps, ref.footsteps, strict=True):
        assert (ours.side, ours.x, ours.y, ours.t_lift, ours.t_land) == \
            (theirs.side, theirs.x, theirs.y, theirs.t_lift, theirs.t_land)
        assert ours.yaw == 0.0
    assert plan.t_end_walk == ref.t_end_walk
    assert plan.initial_feet == {"L": (0.0, 0.05, 0.0), "R": (0.0, -0.05, 0.0)}
    assert plan.footsteps[-1].x == pytest.approx(distance, abs=1e-9)


def test_a_straight_route_of_a_partial_step_ends_at_the_goal():
    """forward 0.61 m (15¼ steps): the first 15 footsteps equal FootstepPlan's
    (17 steps), the 16th lands at 0.61 m (a 0.01 m step) and the 17th closes
    the feet there, at FootstepPlan's times."""
    path = R.cart_path(START, _route((0.61, 0.0, 0.0)), LIMITS)
    plan = R.footsteps_along(path, WALK, CART_OFFSET)
    n = R.steps_for_distance(0.61, WALK.step_length)
    assert n == 17 == plan.n_steps
    ref = FootstepPlan(dc.replace(WALK, n_steps=n), duration=10.0)
    for ours, theirs in zip(plan.footsteps[:15], ref.footsteps[:15], strict=True):
        assert (ours.side, ours.x, ours.y) == (theirs.side, theirs.x, theirs.y)
    assert [fs.x for fs in plan.footsteps[15:]] == pytest.approx([0.61, 0.61], abs=1e-12)
    assert [fs.t_lift for fs in plan.footsteps] == [fs.t_lift for fs in ref.footsteps]


# ---- goals and arcs -----------------------------------------------------------------


@pytest.mark.parametrize("name", list(ROUTES))
def test_the_path_ends_at_every_goal(name):
    """The path of C passes through every goal pose (composed here with
    rotation matrices) to 1e-9 m and 1e-9 rad at its recorded arrival, the
    arrivals are in order with the last at the path's end, and the path is
    continuous in position and heading from segment to segment (1e-12)."""
    route = ROUTES[name]
    path = R.cart_path(START, route, LIMITS)
    goals = _goal_poses(START, route)
    assert [a.goal for a in path.arrivals] == list(range(1, len(goals) + 1))
    for arrival, X in zip(path.arrivals, goals, strict=True):
        x, y, yaw = R.cart_pose_at(path, arrival.s)
        assert math.hypot(x - X[0, 2], y - X[1, 2]) < 1e-9
        assert abs(_wrap(yaw - math.atan2(X[1, 0], X[0, 0]))) < 1e-9
    s = [a.s for a in path.arrivals]
    assert s == sorted(s) and s[-1] == pytest.approx(path.length, abs=1e-12)
    for a, b in zip(path.segments, path.segments[1:], strict=False):
        assert b.s0 == pytest.approx(a.s0 + a.length, abs=1e-12)
        assert np.allclose(a.end, (b.x0, b.y0, b.yaw0), atol=1e-12)


def test_the_square_closes():
    """Four goals `forward 1, turn 90°` bring C back to its start position with
    its heading turned by 360° (the path's heading is continuous), to 1e-9."""
    path = R.cart_path(START, ROUTES["square"], LIMITS)
    x, y, yaw = R.cart_pose_at(path, path.length)
    assert (x, y) == pytest.approx(START[:2], abs=1e-9)
    assert yaw == pytest.approx(2 * math.pi, abs=1e-9)


@pytest.mark.parametrize("name", list(ROUTES))
def test_the_arcs_are_circles_of_the_smallest_radius(name):
    """Every arc of a waypoint path has the radius min_turn_radius (0.10 m), and
    its steering point stays at that distance (1e-12) from the centre computed
    from the arc's start pose, at 20 points along it; C stays at
    hypot(R, axle offset) from that centre."""
    path = R.cart_path(START, ROUTES[name], LIMITS)
    arcs = [seg for seg in path.segments if seg.curvature != 0.0]
    assert arcs
    for seg in arcs:
        radius = 1.0 / abs(seg.curvature)
        assert radius == pytest.approx(LIMITS.min_turn_radius, rel=1e-12)
        sign = math.copysign(1.0, seg.curvature)
        centre = np.array([seg.x0 - sign * radius * math.sin(seg.yaw0),
                           seg.y0 + sign * radius * math.cos(seg.yaw0)])
        for s in np.linspace(seg.s0, seg.s0 + seg.length, 20):
            a = np.array(path.point(s)[:2])
            c = np.array(R.cart_pose_at(path, s)[:2])
            assert np.linalg.norm(a - centre) == pytest.approx(radius, abs=1e-12)
            assert np.linalg.norm(c - centre) == pytest.approx(math.hypot(radius, 0.12),
                                                               abs=1e-12)


@pytest.mark.parametrize("axle_x", [0.0, R.DEFAULT_AXLE_X])
def test_a_u_turn_is_one_half_circle(axle_x):
    """A goal that puts the steering point 2R to the left, turned by 180°, is
    reached by a single left arc of length πR (R = 0.10 m), with C planned
    itself (axle_x 0) or behind the fixed axle (−0.12 m: the waypoint is then
    forward 2·axle_x, as C sits −axle_x ahead of the axle before and after)."""
    r = LIMITS.min_turn_radius
    path = R.cart_path((0.0, 0.0, 0.0), _route((2 * axle_x, 2 * r, 180.0)), LIMITS,
                       axle_x=axle_x)
    assert [seg.curvature for seg in path.segments] == [pytest.approx(1 / r)]
    assert path.length == pytest.approx(math.pi * r, rel=1e-12)


def test_a_sideways_goal_is_reached_with_a_loop():
    """A pure sideways goal (left 0.3 m, no turn) is a goal a Dubins path still
    reaches: three arcs (right-left-right) longer than the 0.3 m offset."""
    path = R.cart_path(START, ROUTES["sideways"], LIMITS)
    assert [math.copysign(1, seg.curvature) for seg in path.segments] == [-1, 1, -1]
    assert path.length > 0.3


def test_the_smallest_turning_radius_is_half_the_track():
    """The derived smallest radius is max(track, foot_width)/2 = 0.10 m for the
    default cart (track 0.20 m) and walk (0.10 m), the limits' default; the
    default steering point is the cart's −wheelbase/2. On a left arc of that
    radius the inner fixed wheel, at (0, track/2) of the axle frame, is the
    turning centre (it does not move, 1e-12) while the outer one moves 2× the
    steering point's arc length; on a 0.2 m arc the inner wheel moves forwards."""
    from cartpush_drake.robots.cart import CartConfig

    cart = CartConfig()
    r_min = R.smallest_turning_radius(cart.track, WALK.foot_width)
    assert r_min == 0.10 == LIMITS.min_turn_radius
    assert R.DEFAULT_AXLE_X == -cart.wheelbase / 2
    arc = R.Segment(0.0, 0.3, 0.0, 0.0, 0.0, 1.0 / r_min)
    path = R.CartPath([arc], R.DEFAULT_AXLE_X, LIMITS, "waypoints")
    inner = np.array([path.point(s, 0.0, cart.track / 2)[:2] for s in (0.0, 0.15, 0.3)])
    assert np.abs(inner - inner[0]).max() < 1e-12
    outer = [np.array(path.point(s, 0.0, -cart.track / 2)[:2]) for s in (0.0, 0.3)]
    assert np.linalg.norm(outer[1] - outer[0]) == pytest.approx(2 * 2 * r_min * math.sin(1.5))
    wide = R.CartPath([R.Segment(0.0, 0.01, 0.0, 0.0, 0.0, 1 / 0.2)], 0.0, LIMITS, "waypoints")
    p0, p1 = wide.point(0.0, 0.0, cart.track / 2), wide.point(0.01, 0.0, cart.track / 2)
    assert p1[0] - p0[0] > 0.0


# ---- footsteps along curved routes ------------------------------------------------


@pytest.mark.parametrize("name", list(ROUTES))
def test_footsteps_stay_within_the_step_limits(name):
    """Along every route each footstep, against its stance foot: lands at most
    max_step_length (0.04 m) from the point beside the stance foot, turns at
    most 10°, and keeps the ankles at least 0.088 m apart across the stance
    foot (all to 1e-9); it lies on the mid-feet path (C shifted back 0.32 m,
    ±0.05 m across, yaw the heading) to 1e-12; the steps are shorter on the
    arcs than on the straights (0.04 m of path between footsteps within one
    straight segment, the sideways route has none), and the feet close on the
    path's end."""
    path = R.cart_path(START, ROUTES[name], LIMITS)
    plan = R.footsteps_along(path, WALK, CART_OFFSET)
    m = _step_measures(plan)
    assert m[:, 0].max() <= LIMITS.max_step_length + 1e-9
    assert m[:, 1].max() <= math.radians(LIMITS.max_turn_per_step_deg) + 1e-9
    assert m[:, 2].min() >= LIMITS.min_foot_separation - 1e-9
    for fs in plan.footsteps:
        expected = _feet_from_cart(path, fs.s)[fs.side]
        assert np.abs(np.array([fs.x, fs.y, fs.yaw]) - expected).max() < 1e-12
    s = np.array([0.0] + [fs.s for fs in plan.footsteps])
    spacing = np.diff(s)
    seg_of = [path.segment_at(v) for v in s[1:]]
    on_arc = [i for i, seg in enumerate(seg_of) if seg.curvature != 0.0
              and path.segment_at(s[i]) is seg and spacing[i] > 0]
    on_line = [i for i, seg in enumerate(seg_of) if seg.curvature == 0.0
               and path.segment_at(s[i]) is seg and s[i] > seg.s0 and i < len(spacing) - 2]
    assert on_arc and (on_line or name == "sideways")  # three arcs, no straight
    assert spacing[on_arc].max() < 0.5 * WALK.step_length
    assert spacing[on_line] == pytest.approx(WALK.step_length, abs=1e-12)
    last, closing = plan.footsteps[-2:]
    assert closing.s == last.s == pytest.approx(path.length, abs=1e-9)


@pytest.mark.parametrize("name", list(ROUTES))
def test_both_feet_land_on_every_goal(name):
    """At every goal's arc length both feet land, one after the other (no step
    of either foot passes it), side by side at the goal's heading (yaw to
    1e-12): the pair, and so the cart it steers, then points along the goal
    heading. Checked on the footsteps' arc lengths and yaws against the
    path's arrivals."""
    path = R.cart_path(START, ROUTES[name], LIMITS)
    plan = R.footsteps_along(path, WALK, CART_OFFSET)
    for a in path.arrivals:
        on = [i for i, fs in enumerate(plan.footsteps) if abs(fs.s - a.s) <= 1e-9]
        assert len(on) >= 2 and on[1] == on[0] + 1, (a.goal, on)
        assert {plan.footsteps[i].side for i in on[:2]} == {"L", "R"}
        for i in on[:2]:
            assert plan.footsteps[i].yaw == pytest.approx(a.pose[2], abs=1e-12)
        for side in "LR":  # no footstep of either side jumps over the goal
            s_side = [0.0] + [fs.s for fs in plan.footsteps if fs.side == side]
            assert not any(u < a.s - 1e-9 and v > a.s + 1e-9
                           for u, v in zip(s_side, s_side[1:], strict=False))


@pytest.mark.parametrize("name", list(ROUTES))
def test_footsteps_are_timed_as_the_footstep_plan(name):
    """Footstep i lifts at initial_stand + double_support + i·step_period and
    lands step_period − double_support later, the first swing left and the sides
    alternating; the walk ends one period after the last lift; the plan's
    arc length s(t) is 0 before the first landing and the path's end after
    the last."""
    plan = R.footsteps_along(R.cart_path(START, ROUTES[name], LIMITS), WALK, CART_OFFSET)
    for i, fs in enumerate(plan.footsteps):
        assert fs.side == "LR"[i % 2]
        assert fs.t_lift == pytest.approx(WALK.initial_stand + DS + i * T, abs=1e-12)
        assert fs.t_land - fs.t_lift == pytest.approx(SS, abs=1e-12)
    assert plan.t_end_walk == pytest.approx(plan.footsteps[-1].t_lift + T, abs=1e-12)
    s = plan.s_at([0.0, plan.footsteps[0].t_lift, plan.t_end_walk, plan.t_end_walk + 5])
    assert s == pytest.approx([0.0, 0.0, plan.path.length, plan.path.length], abs=1e-9)


# ---- velocity mode ------------------------------------------------------------------


def test_a_constant_turn_rate_is_an_arc_of_radius_v_over_omega():
    """forward 0.03 m/s at −2°/s for 20 s: one right arc of radius v/ω =
    0.859 m and length 0.6 m; the steering point ends at (R sin ωt,
    −R(1 − cos ωt)) from its start with heading −40°, and C at 0.12 m
    ahead of it (1e-12)."""
    v, w_deg, t_end = 0.03, -2.0, 20.0
    route = R.RouteConfig(velocity=[R.VelocityCommand(0.0, v, w_deg)])
    path = R.cart_path(START, route, LIMITS, horizon=t_end)
    w = math.radians(w_deg)
    radius = v / abs(w)
    assert radius == pytest.approx(0.8594, abs=1e-4)
    (seg,) = path.segments
    assert 1.0 / seg.curvature == pytest.approx(-radius, rel=1e-12)
    assert path.length == pytest.approx(v * t_end, rel=1e-12)
    a0 = np.array([START[0] - 0.12, 0.0])
    end = path.point(path.length)
    wt = w * t_end
    assert end[:2] == pytest.approx(a0 + [radius * math.sin(abs(wt)),
                                          -radius * (1 - math.cos(wt))], abs=1e-12)
    assert end[2] == pytest.approx(math.radians(-40.0), abs=1e-12)
    c = R.cart_pose_at(path, path.length)
    assert c[:2] == pytest.approx([end[0] + 0.12 * math.cos(wt),
                                   end[1] + 0.12 * math.sin(wt)], abs=1e-12)


def test_the_plan_follows_a_constant_command_at_every_landing():
    """On a constant command the plan's arc length equals the commanded
    v·(t − initial_stand) at every landing (1e-12) once the walk is under way.
    The first landing lags by v·T/4 (0.02 m/s: the right foot starts at 0, not on
    the schedule); at 0.04 m/s the first step is clamped to one step length
    (0.04 m < 1.5·v·T = 0.045 m), the first two landings lag by 0.01 and 0.0025 m,
    and the plan has caught up from the third."""
    for v, first_lags in ((0.02, [-0.02 * T / 4]), (0.04, [0.02 - 0.04 * T, -0.0025])):
        route = R.RouteConfig(velocity=[R.VelocityCommand(0.0, v, 0.0)])
        path = R.cart_path(START, route, LIMITS, horizon=12.0)
        plan = R.footsteps_along(path, WALK, CART_OFFSET)
        t_land = np.array([fs.t_land for fs in plan.footsteps[:-2]])
        lag = plan.s_at(t_land) - v * (t_land - WALK.initial_stand)
        n = len(first_lags)
        assert lag[:n] == pytest.approx(first_lags, abs=1e-12)
        assert np.abs(lag[n:]).max() < 1e-12
    assert plan.footsteps[0].s == pytest.approx(WALK.step_length, abs=1e-12)


def test_a_stop_stands_with_the_feet_together():
    """0.03 m/s, a stop from 6 s to 10 s, 0.03 m/s again (command times from
    the walk start): the feet close at the stop point 0.18 m within 1.5 step
    periods of the stop (the closing step lands at 8.25 s), no foot lifts until
    the next stretch's first lift at initial_stand + 10 + double_support =
    11.65 s, the plan's s(t) stays 0.18 m meanwhile, the ankles are side by side
    0.10 m apart, and the plan records the stand."""
    route = R.RouteConfig(velocity=[R.VelocityCommand(0.0, 0.03, 0.0),
                                    R.VelocityCommand(6.0, 0.0, 0.0),
                                    R.VelocityCommand(10.0, 0.03, 0.0)])
    path = R.cart_path(START, route, LIMITS, horizon=14.0)
    assert path.stops == [(6.0, 10.0, pytest.approx(0.18))]
    plan = R.footsteps_along(path, WALK, CART_OFFSET)
    t_stop, t_go = WALK.initial_stand + 6.0, WALK.initial_stand + 10.0
    before = [fs for fs in plan.footsteps if fs.t_lift < t_stop + 1.5 * T]
    after = [fs for fs in plan.footsteps if fs.t_lift >= t_stop + 1.5 * T]
    close = before[-1]
    assert close.t_land == pytest.approx(8.25) and close.t_land <= t_stop + 1.5 * T
    assert before[-2].s == close.s == pytest.approx(0.18, abs=1e-12)
    assert after[0].t_lift == pytest.approx(t_go + DS, abs=1e-12) and after[0].side == "L"
    ts = np.linspace(close.t_land, after[0].t_lift, 50)
    assert plan.s_at(ts) == pytest.approx(np.full(50, 0.18), abs=1e-12)
    a, b = np.array([before[-2].x, before[-2].y]), np.array([close.x, close.y])
    assert np.linalg.norm(a - b) == pytest.approx(WALK.foot_width, abs=1e-12)
    assert (close.t_land, after[0].t_lift, 0.18) == pytest.approx(plan.stands[1])


def test_a_command_too_fast_for_its_arc_is_refused():
    """0.04 m/s on a 0.3 m radius needs 0.03 m of path per 0.75 s step; the
    inner foot's step may close the ankles by at most 12 mm, which allows only
    about 0.3 m × 0.012/0.20 = 0.018 m: a one-line ValueError; the straight
    limit is one step length per step."""
    assert R.path_per_step(math.inf, WALK, CART_OFFSET, LIMITS) == \
        pytest.approx(WALK.step_length, abs=1e-12)
    room = R.path_per_step(0.3, WALK, CART_OFFSET, LIMITS)
    assert room == pytest.approx(0.3 * 0.012 / (CART_OFFSET - 0.12), rel=0.05)
    w = math.degrees(0.04 / 0.3)
    route = R.RouteConfig(velocity=[R.VelocityCommand(0.0, 0.04, w)])
    path = R.cart_path(START, route, LIMITS, horizon=5.0)
    with pytest.raises(ValueError, match=r"needs 0\.03 m of path per step") as e:
        R.footsteps_along(path, WALK, CART_OFFSET)
    assert "\n" not in str(e.value)


# ---- settings and errors -----------------------------------------------------------


BAD_ROUTES = [
    (R.RouteConfig(), "give waypoints, velocity or plan"),
    (R.RouteConfig(waypoints=[R.Waypoint(0.6)], velocity=[R.VelocityCommand(0.0, 0.03)]),
     "not both"),
    (R.RouteConfig(velocity=[R.VelocityCommand(0.0, 0.03), R.VelocityCommand(2.0, -0.01)]),
     r"velocity command 2 forward -0\.01 m/s < 0"),
    (R.RouteConfig(velocity=[R.VelocityCommand(0.0, 0.0, 5.0)]),
     r"velocity command 1 turns on a radius of 0 m.*smallest turning radius 0\.1 m"),
    (R.RouteConfig(velocity=[R.VelocityCommand(0.0, 0.01, 10.0)]),
     r"velocity command 1 turns on a radius of 0\.0573 m"),
    (R.RouteConfig(velocity=[R.VelocityCommand(1.0, 0.03), R.VelocityCommand(1.0, 0.0)]),
     "velocity command 2 time 1.0 s"),
    (_route((0.6, 0.0, 0.0), (0.0, 0.0, 0.0)), "waypoint 2 is the previous goal"),
    (_route((0.6, 0.0, 200.0)), r"waypoint 1 turn_deg must be in \[-180, 180\]"),
    (_route((math.nan, 0.0, 0.0)), "waypoint 1 has a non-finite value"),
    (dc.replace(_route((0.6, 0, 0)), limits=R.RouteLimits(max_turn_per_step_deg=45.0)),
     "max_turn_per_step_deg must be in"),
    (dc.replace(_route((0.6, 0, 0)), limits=R.RouteLimits(max_step_length=0.1)),
     "max_step_length must be in"),
]


@pytest.mark.parametrize("route, message", BAD_ROUTES)
def test_bad_routes_raise_one_line_errors(route, message):
    """Each bad route (no mode, both modes, a negative speed, a turn on the spot or
    below the smallest radius, times not increasing, a null or over-turned or
    non-finite waypoint, limits above NAOqi's) raises a one-line ValueError that
    names the item (1-based) and the offending value."""
    with pytest.raises(ValueError, match=message) as e:
        route.validate()
    assert "\n" not in str(e.value)
    with pytest.raises(ValueError, match=message):
        R.cart_path(START, route, horizon=10.0)


def test_bad_calls_raise_one_line_errors():
    """A velocity route without a horizon, a walk whose step is longer than
    the limit, and feet narrower than the smallest separation raise one-line
    ValueErrors naming the setting; a horizon before a later command drops
    that command (a run shorter than the command list): the path is the first
    command's alone, 0.03 m/s for 2 s."""
    route = R.RouteConfig(velocity=[R.VelocityCommand(0.0, 0.03)])
    with pytest.raises(ValueError, match="needs a horizon > 0 s"):
        R.cart_path(START, route)
    two = R.RouteConfig(velocity=[R.VelocityCommand(0.0, 0.03),
                                  R.VelocityCommand(5.0, 0.02, -2.0)])
    short = R.cart_path(START, two, horizon=2.0)
    assert sum(seg.length for seg in short.segments) == pytest.approx(0.06, abs=1e-12)
    assert all(seg.curvature == 0.0 for seg in short.segments)
    path = R.cart_path(START, _route((0.6, 0.0, 0.0)))
    for walk, message in ((dc.replace(WALK, step_length=0.05), "walk.step_length 0.05 m"),
                          (dc.replace(WALK, foot_width=0.08), "walk.foot_width 0.08 m")):
        with pytest.raises(ValueError, match=message) as e:
            R.footsteps_along(path, walk, CART_OFFSET)
        assert "\n" not in str(e.value)


YAML_WAYPOINTS = """
route:
  waypoints:
    - {forward: 0.6, left: 0.0, turn_deg: 0.0}
    - {forward: 0.3, left: -0.1, turn_deg: -30.0}
    - {forward: 0.6, left: 0.0, turn_deg: 0.0}
"""
YAML_VELOCITY = """
route:
  velocity:
    - {time: 0.0, forward: 0.04, turn_deg_s: 0.0}
    - {time: 12.0, forward: 0.0, turn_deg_s: 0.0}
    - {time: 16.0, forward: 0.03, turn_deg_s: -2.0}
  limits: {max_turn_per_step_deg: 8.0}
"""


def test_the_yaml_examples_load_with_yaml_load_typed():
    """Both documented YAML forms load with Drake's yaml_load_typed into
    RouteConfig (the omitted keys at their defaults) and validate; the
    velocity form's plan stops at 0.48 m (12 s × 0.04 m/s)."""
    from pydrake.common.yaml import yaml_load_typed

    wp = yaml_load_typed(schema=R.RouteConfig, data=YAML_WAYPOINTS, child_name="route")
    assert wp == ROUTES["locomanip"]
    wp.validate()
    vel = yaml_load_typed(schema=R.RouteConfig, data=YAML_VELOCITY, child_name="route")
    assert vel.velocity[2] == R.VelocityCommand(16.0, 0.03, -2.0)
    assert vel.limits == R.RouteLimits(max_turn_per_step_deg=8.0)
    assert vel.waypoints == []
    vel.validate()
    path = R.cart_path(START, vel, horizon=24.0)
    assert path.stops == [(12.0, 16.0, pytest.approx(0.48, abs=1e-12))]


def test_every_route_field_is_documented():
    """Every field of the RouteConfig tree (and of the footstep, segment and
    arrival records) has a non-empty entry in its class's Args section, read
    by the scenario reference's own parser."""
    spec = importlib.util.spec_from_file_location(
        "scenario_reference", ROOT / "docs" / "_ext" / "scenario_reference.py")
    ref = importlib.util.module_from_spec(spec)
    sys.modules["scenario_reference"] = ref
    spec.loader.exec_module(ref)
    for cls in (R.RouteConfig, R.Waypoint, R.VelocityCommand, R.RouteLimits,
                R.RouteFootstep, R.Segment, R.GoalArrival, R.CartPath, R.RoutePlan):
        entries = ref.args_section(cls)
        missing = [f.name for f in dc.fields(cls) if not entries.get(f.name, "").strip()]
        assert missing == [], cls.__name__


def test_plot_route_draws_the_path_goals_and_footsteps():
    """plot_route draws one sole outline per footstep (the first one's corners
    are the sole's toe/heel and inner/outer edges about the ankle), the cart
    path from C's start to its end, the fixed axle's path, and one arrow per
    goal."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cartpush_drake.robots import nao

    path = R.cart_path(START, ROUTES["locomanip"], LIMITS)
    plan = R.footsteps_along(path, WALK, CART_OFFSET)
    fig, ax = plt.subplots()
    try:
        R.plot_route(ax, path, plan.footsteps)
        assert len(ax.patches) == plan.n_steps
        first = ax.patches[0].get_xy()[:4]
        fs = plan.footsteps[0]
        assert first[:, 0] == pytest.approx(fs.x + np.array([nao.SOLE_TOE_X, nao.SOLE_TOE_X,
                                                             nao.SOLE_HEEL_X, nao.SOLE_HEEL_X]))
        assert first[:, 1] == pytest.approx(fs.y + np.array([-nao.SOLE_INNER_Y, nao.SOLE_OUTER_Y,
                                                             nao.SOLE_OUTER_Y, -nao.SOLE_INNER_Y]))
        cart_line, axle_line = ax.lines
        assert cart_line.get_xydata()[0] == pytest.approx(START[:2])
        assert cart_line.get_xydata()[-1] == pytest.approx(path.arrivals[-1].pose[:2])
        assert axle_line.get_xydata()[0] == pytest.approx([START[0] - 0.12, 0.0])
        (arrows,) = ax.collections
        assert len(arrows.get_offsets()) == 3
    finally:
        plt.close(fig)


def test_turning_drag_ratio_against_the_wheels_by_hand():
    """The along-heading rolling drag of the caster cart on an arc over its
    straight drag, against the four wheels summed by hand: 1 straight; at
    R = track/2 = 0.10 m (wheelbase 0.24 m) the inner fixed wheel stands (0),
    the outer rolls along the heading (1), the inner caster moves sideways
    (0), the outer at 0.2/|(0.2, 0.24)| = 0.640: 0.410; at R = 0.5 m the mean
    of 1, 1, 0.4/|(0.4, 0.24)|, 0.6/|(0.6, 0.24)|; the sign of the turn does
    not matter."""
    from cartpush_drake.routes import turning_drag_ratio

    r = turning_drag_ratio(np.array([0.0, 10.0, -10.0, 2.0]), 0.20, 0.24)
    by_hand_min = (1.0 + 0.0 + 0.0 + 0.2 / np.hypot(0.2, 0.24)) / 4
    by_hand_05 = (2.0 + 0.4 / np.hypot(0.4, 0.24) + 0.6 / np.hypot(0.6, 0.24)) / 4
    np.testing.assert_allclose(r, [1.0, by_hand_min, by_hand_min, by_hand_05], rtol=1e-12)
    assert by_hand_min == pytest.approx(0.410, abs=1e-3)
