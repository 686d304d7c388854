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
    assert ins == {"zmp_offset": 2, "plan": 0, "side_trim": 2}  # plan: abstract
    assert outs == {"zmp_ref_window": 302, "zmp_ref": 2, "heading": 1, "offset": 2,
                    "drag_lean": 1}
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
    np.testing.assert_array_equal(dut.offset_output.Eval(ctx), [0.01, -0.002])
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


def test_the_offset_follows_the_turning_drag_on_a_route():
    """On a route's plan with the cart's drag ratio κ (a square's 90° turn on
    the smallest radius), each window sample's offset along the heading is
    ``κ o_x + (κ − 1) o_cart`` rotated by the plan's heading there: o_x on the
    straight before the turn, 0.41 o_x − 0.59 o_cart on the arc; the
    ``offset`` output is the sample at k+1 of the window, ``drag_lean``
    (1 − κ̄)(o_x + o_cart) there with κ̄ the ratio's ±0.5 s moving average
    (0 on the straight)."""
    from cartpush_drake.routes import turning_drag_ratio
    from cartpush_drake.scenario import parse_scenario
    from cartpush_drake.systems.footstep_planner import FootstepPlanner

    s = parse_scenario("duration: 40.0\nroute: {waypoints: [{forward: 0.3, left: 0.22, "
                       "turn_deg: 90.0}]}")
    planner = FootstepPlanner(s.walk, s.duration, route=s.route, cart_offset=0.2,
                              axle_x=-0.12, cart_wheels=(0.20, 0.24))
    plan = planner.initial_plan
    kappa_arc = float(turning_drag_ratio(10.0, 0.20, 0.24))
    assert kappa_arc == pytest.approx(0.41, abs=0.005)
    t = np.arange(0.0, 40.0, 0.01)
    kappa = plan.drag_ratios(t)
    assert kappa[0] == 1.0 and np.min(kappa) == pytest.approx(kappa_arc)
    curv = planner.route_plan.curvatures(t)
    np.testing.assert_array_equal(kappa < 1.0, np.abs(curv) > 0)
    ox, o_cart = 0.004, 0.005
    dut = ZmpReference(0.01, 150, 40.0, cart_drag_offset=o_cart)
    ctx = dut.CreateDefaultContext()
    dut.plan_input.FixValue(ctx, plan)
    dut.zmp_offset_input.FixValue(ctx, [ox, 0.0])
    t_arc = float(t[np.argmin(kappa)])  # the first tick on the arc
    for t0 in (1.0, t_arc - 0.5, t_arc):
        ctx.SetTime(t0)
        w = dut.zmp_ref_window_output.Eval(ctx)
        k = int(round(t0 / 0.01)) + np.arange(151)
        ref = plan.zmp_reference(k * 0.01)
        kk = plan.drag_ratios(k * 0.01)
        psi = plan.headings(k * 0.01)
        along = kk * ox + (kk - 1.0) * o_cart
        np.testing.assert_allclose(w[:151], ref[:, 0] + along * np.cos(psi), atol=1e-15)
        np.testing.assert_allclose(w[151:], ref[:, 1] + along * np.sin(psi), atol=1e-15)
        np.testing.assert_allclose(dut.offset_output.Eval(ctx),
                                   [w[1] - ref[1, 0], w[152] - ref[1, 1]], atol=1e-15)
    ctx.SetTime(t_arc)
    assert dut.offset_output.Eval(ctx)[0] ** 2 + dut.offset_output.Eval(ctx)[1] ** 2 == \
        pytest.approx((kappa_arc * ox + (kappa_arc - 1.0) * o_cart) ** 2, rel=1e-9)
    raw = dut.sampled_drag_ratio(plan)
    smooth = np.convolve(np.pad(raw, 50, mode="edge"), np.ones(101) / 101, mode="valid")
    np.testing.assert_allclose(dut.smoothed_drag_ratio(raw), smooth, atol=1e-12)
    for t0 in (t_arc - 0.5, t_arc, t_arc + 1.0):
        ctx.SetTime(t0)
        k1 = int(round(t0 / 0.01)) + 1
        assert dut.drag_lean_output.Eval(ctx)[0] == pytest.approx(
            (1.0 - smooth[k1]) * (ox + o_cart), rel=1e-12, abs=1e-15)
    ctx.SetTime(t_arc + 1.0)
    assert dut.drag_lean_output.Eval(ctx)[0] > 0.004
    ctx.SetTime(1.0)
    assert dut.drag_lean_output.Eval(ctx)[0] == 0.0


def test_the_side_trim_follows_the_left_foot_weight():
    """A trim (t_L, t_R) = (+2, −1) mm adds w_L t_L + (1 − w_L) t_R to each
    window sample's x, w_L the plan's left-foot weight there, and the same at
    the next tick to the offset output; y is untouched. Unconnected or zero:
    the window is the untrimmed one, bit for bit."""
    plan = FootstepPlan(WalkConfig(), 6.0)
    dut = ZmpReference(0.01, 150, 6.0)
    ctx = dut.CreateDefaultContext()
    dut.plan_input.FixValue(ctx, plan)
    dut.zmp_offset_input.FixValue(ctx, [0.01, 0.0])
    ctx.SetTime(2.0)
    plain = dut.zmp_ref_window_output.Eval(ctx).copy()
    plain_offset = dut.offset_output.Eval(ctx).copy()
    dut.side_trim_input.FixValue(ctx, [0.0, 0.0])
    np.testing.assert_array_equal(dut.zmp_ref_window_output.Eval(ctx), plain)
    dut.side_trim_input.FixValue(ctx, [0.002, -0.001])
    w = dut.zmp_ref_window_output.Eval(ctx)
    t = np.arange(200, 351) * 0.01
    wl = np.array([plan.support_phase(float(ti))[1] for ti in t])
    assert wl.min() == 0.0 and wl.max() == 1.0  # both feet in the window
    np.testing.assert_allclose(w[:151] - plain[:151], 0.002 * wl - 0.001 * (1 - wl),
                               atol=1e-15)
    np.testing.assert_array_equal(w[151:], plain[151:])
    wl1 = plan.support_phase(2.01)[1]
    np.testing.assert_allclose(dut.offset_output.Eval(ctx) - plain_offset,
                               [0.002 * wl1 - 0.001 * (1 - wl1), 0.0], atol=1e-15)
