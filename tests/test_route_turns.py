"""Tight turns in the estimators' step means: a step of a route whose swing
foot turns by more than ``estimator.max_step_turn_deg`` (6°), and the
``turn_settle_steps`` (1) steps after it, belong to no step
(``FootstepPlan.turn_pauses``, merged with the stops by
``estimation.plan_pauses``): in a 90° turn on the smallest radius the empty
cart's push along the heading falls from 0.98 N to 0.29–0.56 N per step, which
the change detector read as a lighter level, and then the straight after the
turn as a load (6 false triggers on the empty square)."""

import math

import numpy as np
import pytest

from cartpush_drake.estimation import WholeStepMeans, plan_pauses
from cartpush_drake.gait import in_pause
from cartpush_drake.scenario import parse_scenario
from cartpush_drake.systems.footstep_planner import FootstepPlanner
from cartpush_drake.systems.mass_estimator import MassEstimatorConfig

SQUARE = ("duration: 125.0\nroute: {waypoints: [{forward: 0.78, left: 0.22, turn_deg: 90.0}, "
          "{forward: 0.78, left: 0.22, turn_deg: 90.0}]}")
#: A gentle arc: 0.03 m/s at -2 deg/s (radius 0.86 m), 3 deg per swing.
ARC = "duration: 30.0\nroute: {velocity: [{time: 0.0, forward: 0.03, turn_deg_s: -2.0}]}"
MAX_TURN = math.radians(6.0)


def _plan(text):
    s = parse_scenario(text)
    return FootstepPlanner(s.walk, s.duration, route=s.route, cart_offset=0.2,
                           axle_x=-0.12).initial_plan


def _swing_turns(plan):
    """Per footstep: its swing foot's yaw change against its own previous
    footstep (or its start pose) [rad], computed here from the footsteps."""
    last = {"L": 0.0, "R": 0.0}
    out = []
    for fs in plan.footsteps:
        out.append(abs(fs.yaw - last[fs.side]))
        last[fs.side] = fs.yaw
    return np.array(out)


def test_the_turning_steps_and_one_after_belong_to_no_step():
    """On two 90° turns of the square: every step whose swing foot turns by
    more than 6° and the step after it lie wholly in a turn pause; every other
    step wholly outside; two pauses (one per turn), each from a step boundary
    to a step boundary."""
    plan = _plan(SQUARE)
    bounds = plan.step_boundaries()
    turns = _swing_turns(plan)
    pauses = plan_pauses(plan, MAX_TURN, 1)
    assert pauses.shape == (2, 2)
    assert set(pauses.ravel()) <= set(bounds)
    left_out = {i for i in range(len(turns)) if turns[i] > MAX_TURN}
    left_out |= {i + 1 for i in left_out if i + 1 < len(turns)}
    assert len(left_out) >= 2 * 9  # 90° at most 10° a step: at least nine steps a turn
    for i in range(len(plan.footsteps)):
        inside = [in_pause(pauses, t) for t in np.linspace(bounds[i], bounds[i + 1], 7)[:-1]]
        assert all(inside) if i in left_out else not any(inside), i


def test_a_gentle_arc_and_a_straight_walk_keep_every_step():
    """A turn of 3° per swing (radius 0.86 m; 3.75° at its start) is below the 6° bound: no turn
    pause; a straight walk has none either; with ``max_turn`` None only the
    stops are returned (the same object as ``stand_pauses``)."""
    arc = _plan(ARC)
    assert 0.0 < _swing_turns(arc).max() < MAX_TURN
    assert arc.turn_pauses(MAX_TURN).shape == (0, 2)
    straight = _plan("duration: 12.0")
    assert straight.turn_pauses(MAX_TURN).shape == (0, 2)
    assert plan_pauses(arc, None) is arc.stand_pauses()


def test_the_step_means_skip_the_turn():
    """WholeStepMeans with the merged pauses returns no step that overlaps a
    turn: the finished steps' indices are exactly the steps outside the
    pauses (after the first), each with the mean of its constant push."""
    plan = _plan(SQUARE)
    pauses = plan_pauses(plan, MAX_TURN, 1)
    bounds = plan.step_boundaries()
    means, acc, got = WholeStepMeans(0, 0.25), WholeStepMeans.initial(), []
    for t in np.arange(0.01, bounds[-1] + 0.5, 0.01):
        step = means.update(acc, float(t), bounds, lambda: (1.0, 2.0, 0.0, False), pauses)
        if step is not None:
            got.append(step.index)
            assert step.mean_f == pytest.approx(2.0)
    def paused(i):
        return any(in_pause(pauses, t) for t in np.linspace(bounds[i], bounds[i + 1], 7)[:-1])

    outside = [i for i in range(len(bounds) - 1) if not paused(i)]
    assert got == outside


def test_bad_turn_bounds_are_one_line_errors():
    """max_step_turn_deg must be > 0 (NaN refused; .inf keeps every step) and
    turn_settle_steps >= 0."""
    MassEstimatorConfig(max_step_turn_deg=math.inf).validate()
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="max_step_turn_deg"):
            MassEstimatorConfig(max_step_turn_deg=bad).validate()
    with pytest.raises(ValueError, match="turn_settle_steps"):
        MassEstimatorConfig(turn_settle_steps=-1).validate()


def test_merge_intervals():
    """Unsorted, overlapping and touching intervals merge into disjoint ones
    in time order; an empty list gives a (0, 2) array."""
    from cartpush_drake.gait import merge_intervals

    got = merge_intervals([(5.0, 6.0), (1.0, 2.0), (1.5, 3.0), (3.0, 4.0), (7.0, 7.5)])
    np.testing.assert_array_equal(got, [[1.0, 4.0], [5.0, 6.0], [7.0, 7.5]])
    assert merge_intervals([]).shape == (0, 2)
