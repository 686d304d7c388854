"""ZmpReference: the preview window of the footstep plan's ZMP reference and
its offset, checked against the plan."""

import numpy as np
import pytest
from helpers import ports

from cartpush_drake.gait import FootstepPlan, WalkConfig
from cartpush_drake.systems.zmp_reference import ZmpReference


def test_zmp_reference_window_and_offset():
    """The window holds the plan of the ``plan`` input at ticks k..k+N plus the
    offset; zmp_ref has no offset."""
    plan = FootstepPlan(WalkConfig(), 5.0)
    dut = ZmpReference(0.01, 150, 5.0)
    ins, outs = ports(dut)
    assert ins == {"zmp_offset": 2, "plan": 0}  # plan: abstract
    assert outs == {"zmp_ref_window": 302, "zmp_ref": 2, "heading": 1}
    ctx = dut.CreateDefaultContext()
    dut.plan_input.FixValue(ctx, plan)
    ctx.SetTime(1.0)
    dut.zmp_offset_input.FixValue(ctx, [0.01, -0.002])
    w = dut.zmp_ref_window_output.Eval(ctx)
    k = np.arange(100, 251) * 0.01
    expected = plan.zmp_reference(k)
    np.testing.assert_allclose(w[:151], expected[:, 0] + 0.01)
    np.testing.assert_allclose(w[151:], expected[:, 1] - 0.002)
    np.testing.assert_allclose(dut.zmp_ref_output.Eval(ctx), plan.zmp_reference(1.0))
    # 1.6 s: during the first ZMP ramp onto the right foot (y from 0 to −0.05)
    ctx.SetTime(1.6)
    assert dut.zmp_ref_output.Eval(ctx)[1] == pytest.approx(-0.05 * 0.1 / 0.15)


def test_the_heading_output_is_the_plans_at_the_next_tick():
    """On a route's plan the heading output at tick k is the plan's heading at
    tick k+1 (the sample of the window whose offset rotation the controller's
    updated ZMP belongs to); on the straight walk it is 0."""
    from cartpush_drake.scenario import parse_scenario
    from cartpush_drake.systems.footstep_planner import FootstepPlanner

    s = parse_scenario("duration: 30.0\nroute: {velocity: [{time: 0.0, forward: 0.03, "
                       "turn_deg_s: 5.0}]}")
    plan = FootstepPlanner(s.walk, s.duration, route=s.route, cart_offset=0.2,
                           axle_x=-0.12).initial_plan
    dut = ZmpReference(0.01, 150, 30.0)
    ctx = dut.CreateDefaultContext()
    dut.plan_input.FixValue(ctx, plan)
    dut.zmp_offset_input.FixValue(ctx, [0.0, 0.0])
    ctx.SetTime(12.0)
    psi = dut.heading_output.Eval(ctx)[0]
    assert psi == pytest.approx(plan.heading(12.01), abs=1e-12) and psi > 0.1
    straight = ZmpReference(0.01, 150, 5.0)
    ctx = straight.CreateDefaultContext()
    straight.plan_input.FixValue(ctx, FootstepPlan(WalkConfig(), 5.0))
    ctx.SetTime(1.0)
    assert straight.heading_output.Eval(ctx)[0] == 0.0
