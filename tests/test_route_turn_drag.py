"""A 90° turn on the smallest radius in full physics (``route_locomanip``'s
settings: realistic sensors, the default robot side, the cart on swivel
casters, empty): the cart's rolling drag along its heading falls to the
analytic ratio of :func:`~cartpush_drake.routes.turning_drag_ratio`, and the
ZMP reference that carries that ratio keeps the local ZMP of every turning
step at the straight walk's, with the cart on its path."""

import math

import numpy as np
import pytest

from cartpush_drake.routes import turning_drag_ratio
from cartpush_drake.scenario import parse_scenario
from cartpush_drake.simulation import simulate

#: 0.2 m straight, a quarter circle of 0.10 m to the left, 0.12 m straight on
ROUTE = ("route: {waypoints: [{forward: 0.18, left: 0.22, turn_deg: 90.0}, "
         "{forward: 0.12, left: 0.0, turn_deg: 0.0}]}")


@pytest.fixture(scope="module")
def turn():
    scenario = parse_scenario(f"base: route_locomanip\nduration: 24.0\n{ROUTE}")
    r = simulate(scenario)
    plan, t = r.plan, r.series["t"]
    psi = plan.headings(t)
    f = r.series["force_true"]
    push = f[0] * np.cos(psi) + f[1] * np.sin(psi)
    kappa = plan.drag_ratios(t)
    steps = []  # per whole step: (planned drag ratio, local ZMP x, true push along ψ)
    for k in range(2, len(plan.footsteps) - 1):
        sel = (t >= plan.footsteps[k].t_lift) & (t < plan.footsteps[k + 1].t_lift)
        steps.append((float(np.mean(kappa[sel])), float(np.mean(r.series["deviation"][0][sel])),
                      float(np.mean(push[sel]))))
    return r, steps


def test_the_turning_cart_drags_by_the_analytic_ratio(turn):
    """The true hand push along the plan's heading, averaged over the steps
    on the arc, over its average on the four straight steps before it, is
    the planned drag ratio averaged over the same steps (0.41 on the arc of
    R = 0.10 m, :func:`turning_drag_ratio`) within 0.05; no fall."""
    r, steps = turn
    assert r.metrics["fell"] is False
    assert [k for k, _, _ in steps[:4]] == [1.0] * 4
    straight = np.mean([p for _, _, p in steps[:4]])
    arc = [(k, p) for k, _, p in steps if k < 1.0]
    assert len(arc) >= 10
    assert min(k for k, _ in arc) == pytest.approx(turning_drag_ratio(10.0, 0.20, 0.24))
    measured = np.mean([p for _, p in arc]) / straight
    assert measured == pytest.approx(np.mean([k for k, _ in arc]), abs=0.05)


def test_every_turning_step_keeps_the_straight_local_zmp(turn):
    """Each whole step's mean local ZMP x (along the heading, the true centre
    of pressure's judge) on the arc and after it is within 2 mm of the mean
    of the straight steps before the turn (without the drag ratio in the
    reference the arc's steps sat 2–4 mm forward); the cart's last goal is
    reached within 1 cm and 1°."""
    r, steps = turn
    base = np.mean([d for _, d, _ in steps[:4]])
    worst = max(abs(d - base) for _, d, _ in steps[4:])
    assert worst < 0.002
    assert r.metrics["route_completed"] is True
    assert r.metrics["cart_goal_position_error_m"] < 0.01
    assert r.metrics["cart_goal_heading_error_deg"] < 1.0
    assert math.isfinite(base)
