"""The WalkingIK system: ports, the CoM correction, the hands following the CoM
plan, the first-order hold and the foot-force difference control, checked by
forward kinematics."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import PortDataType

from cartpush_drake.gait import FootstepPlan, WalkConfig
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.routes import RouteConfig, Waypoint, cart_path, footsteps_along
from cartpush_drake.systems.footstep_planner import FootstepPlanner
from cartpush_drake.systems.walking_ik import WalkingIK, WalkingIKConfig


def _walking_ik(plant, nao, **kw):
    plan = FootstepPlan(WalkConfig(step_length=0.03, zmp_forward_offset=0.015), 6.0)
    cfg = WalkingIKConfig(**kw)
    return WalkingIK(plant, nao, cfg, initial_com=(0.015, 0.0),
                     initial_feet=plan.feet_positions(0.0)), plan


def test_walking_ik_ports(nao_plant):
    """Port names and sizes: com_plan 6, foot_forces 2, the abstract plan in;
    desired_state 2·25 (q_d; v_d per actuator), torso_target 3, feet_target 6,
    fdc_offset 1."""
    plant, nao = nao_plant
    dut, _ = _walking_ik(plant, nao)
    assert dut.get_input_port(0).get_name() == "com_plan"
    assert dut.com_plan_input.size() == 6
    assert dut.foot_forces_input.size() == 2
    assert dut.get_input_port(2).get_name() == "plan"
    assert dut.plan_input.get_data_type() == PortDataType.kAbstractValued
    assert dut.desired_state_output.size() == 2 * plant.num_actuators(nao) == 50
    assert dut.GetOutputPort("torso_target").size() == 3
    assert dut.GetOutputPort("feet_target").size() == 6
    assert dut.GetOutputPort("fdc_offset").size() == 1


def test_com_correction_puts_whole_body_com_on_plan(nao_plant):
    """The fixed point (10 iterations from δ = 0; the running system warm-starts
    and needs 2) puts the whole-body CoM within 0.01 mm of the plan (arms
    forward, swing foot raised); without correction the error is the
    arms-forward offset of about 2 cm."""
    plant, nao = nao_plant
    dut, _ = _walking_ik(plant, nao)
    feet = {"L": np.array([0.05, 0.05, 0.015]), "R": np.array([0.02, -0.05, 0.0])}
    target = np.array([0.04, -0.03])
    q, _, p_t = dut.solve(target, feet)
    com = dut.whole_body_com(q)
    assert np.abs(com[:2] - target).max() < 1e-5
    q0, _, _ = dut.solve(target, feet, iterations=0)
    err0 = dut.whole_body_com(q0)[:2] - target
    assert 0.015 < err0[0] < 0.03
    # the feet are where they were asked to be (IK exact in world)
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, nao, q)
    for side, name in (("L", nao_model.LEFT_SOLE), ("R", nao_model.RIGHT_SOLE)):
        p = plant.GetFrameByName(name, nao).CalcPoseInWorld(ctx).translation()
        assert np.allclose(p, feet[side], atol=1e-12)


def test_hands_follow_com_plan(nao_plant):
    """Moving the CoM plan 10 mm forward with the feet fixed moves the torso by
    less (the legs' CoM stays back) but the hands by 10 ± 0.05 mm."""
    plant, nao = nao_plant
    dut, _ = _walking_ik(plant, nao)
    feet = {"L": np.array([0.0, 0.05, 0.0]), "R": np.array([0.0, -0.05, 0.0])}
    ctx = plant.CreateDefaultContext()

    def hands_and_torso(cx):
        q, _, p_t = dut.solve([cx, 0.0], feet, iterations=12)
        plant.SetPositions(ctx, nao, q)
        hx = np.mean([plant.GetFrameByName(h, nao).CalcPoseInWorld(ctx)
                      .translation()[0]
                      for h in (nao_model.LEFT_HAND, nao_model.RIGHT_HAND)])
        return hx, p_t[0]

    h0, t0 = hands_and_torso(0.015)
    h1, t1 = hands_and_torso(0.025)
    assert h1 - h0 == pytest.approx(0.010, abs=5e-5)
    assert abs((t1 - t0) - 0.010) > 1e-3  # the torso alone would not do it


def test_first_order_hold_and_fdc(nao_plant):
    """After one tick the desired state interpolates linearly inside the tick
    (midpoint at T/2, v_d = Δq/T), and an overloaded left foot in double
    support raises the left sole target (FDC Δz > 0)."""
    plant, nao = nao_plant
    dut, plan = _walking_ik(plant, nao, fdc_gain=5e-4)
    ctx = dut.CreateDefaultContext()
    x = np.array([0.02, 0.05, 0.0, 0.0, 0.0, 0.0])
    dut.com_plan_input.FixValue(ctx, x)
    dut.foot_forces_input.FixValue(ctx, [40.0, 12.0])  # standing: w_L = 0.5
    dut.plan_input.FixValue(ctx, plan)
    before = dut.desired_state_output.Eval(ctx).copy()
    state = dut.EvalUniquePeriodicDiscreteUpdate(ctx)
    ctx.SetDiscreteState(state)
    ctx.SetTime(0.005)
    mid = dut.desired_state_output.Eval(ctx).copy()
    ctx.SetTime(0.010)
    end = dut.desired_state_output.Eval(ctx).copy()
    nu = 25
    assert np.allclose(mid[:nu], 0.5 * (before[:nu] + end[:nu]), atol=1e-12)
    assert np.allclose(mid[nu:], (end[:nu] - before[:nu]) / 0.01, atol=1e-9)
    assert np.abs(end[:nu] - before[:nu]).max() > 1e-4  # the CoM moved
    dz = dut.GetOutputPort("fdc_offset").Eval(ctx)[0]
    assert dz == pytest.approx(0.01 * 5e-4 * 28.0, rel=1e-9)  # T·K·ΔF
    feet = dut.GetOutputPort("feet_target").Eval(ctx)
    assert feet[2] - feet[5] == pytest.approx(dz, abs=1e-12)


def test_yawed_soles_by_forward_kinematics(nao_plant):
    """Yawed soles (left 0.25 rad one step ahead and raised 1 cm, right
    0.10 rad): the coupled legs put both sole frames on the planned poses
    (position and R_z(ψ)) to 1e-9 by forward kinematics on the plant, both
    HipYawPitch angles equal, the base's quaternion the torso yaw about z
    only, and the fixed point the whole-body CoM within 0.01 mm of the plan."""
    plant, nao = nao_plant
    dut, _ = _walking_ik(plant, nao)
    feet = {"L": np.array([0.05, 0.06, 0.01]), "R": np.array([0.01, -0.045, 0.0])}
    yaws = {"L": 0.25, "R": 0.10}
    target = np.array([0.03, -0.02])
    q, _, p_t = dut.solve(target, feet, yaws=yaws, iterations=12)
    assert np.abs(dut.whole_body_com(q)[:2] - target).max() < 1e-5
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, nao, q)
    for side, name in (("L", nao_model.LEFT_SOLE), ("R", nao_model.RIGHT_SOLE)):
        X = plant.GetFrameByName(name, nao).CalcPoseInWorld(ctx)
        np.testing.assert_allclose(X.translation(), feet[side], atol=1e-9)
        c, s = np.cos(yaws[side]), np.sin(yaws[side])
        np.testing.assert_allclose(X.rotation().matrix(),
                                   [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], atol=1e-9)
    hyp = [plant.GetJointByName(n, nao).get_angle(ctx)
           for n in ("LHipYawPitch", "RHipYawPitch")]
    assert hyp[0] == hyp[1] != 0.0
    w, x, y, z = q[:4]
    assert x == 0.0 and y == 0.0 and w * w + z * z == pytest.approx(1.0, abs=1e-15)
    torso = plant.GetBodyByName(nao_model.TORSO_BODY, nao).EvalPoseInWorld(ctx)
    np.testing.assert_allclose(torso.translation(), p_t, atol=1e-15)
    # the torso yaw lies between the feet yaws (the legs share the one motor)
    psi = 2.0 * np.arctan2(z, w)
    assert 0.10 < psi < 0.25


def test_walking_ik_on_a_turning_plan_puts_the_soles_on_the_planned_poses(nao_plant):
    """The system on a route's plan, ticked every 50 ms through the first
    turning step: the targets of ``t_{k+1}`` (the desired joints at the end of
    the tick, the torso target, the torso yaw output) put both soles on the
    plan's ``feet_poses(t_{k+1})`` to 1e-9 by FK on the plant."""
    plant, nao = nao_plant
    walk = WalkConfig(step_length=0.03, zmp_forward_offset=0.015, initial_stand=0.2)
    route = RouteConfig(waypoints=[Waypoint(forward=0.3, left=-0.1, turn_deg=-30.0)])
    plan = FootstepPlanner(walk, 10.0, route=route, cart_offset=0.3,
                           axle_x=-0.12).initial_plan
    turn = next(fs for fs in plan.footsteps if fs.yaw != 0.0)
    dut = WalkingIK(plant, nao, WalkingIKConfig(fdc_gain=0.0), initial_com=(0.015, 0.0),
                    initial_feet=plan.feet_positions(0.0))
    ctx = dut.CreateDefaultContext()
    dut.plan_input.FixValue(ctx, plan)
    dut.com_plan_input.FixValue(ctx, [0.015, 0.0, 0.0, 0.0, 0.0, 0.0])
    kin = plant.CreateDefaultContext()
    q_inst = dut.initial_positions()
    act = [plant.get_joint_actuator(i).joint() for i in plant.GetJointActuatorIndices(nao)]
    checked = 0
    for t in np.arange(turn.t_lift, turn.t_land + 0.2, 0.05):
        ctx.SetTime(t)
        ctx.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(ctx))
        ctx.SetTime(t + 0.01)
        qa = dut.desired_state_output.Eval(ctx)[:len(act)]
        psi = dut.GetOutputPort("torso_yaw").Eval(ctx)[0]
        plant.SetPositions(kin, nao, q_inst)
        for joint, value in zip(act, qa, strict=True):
            joint.set_angle(kin, value)
        hyp = plant.GetJointByName("LHipYawPitch", nao).get_angle(kin)
        plant.GetJointByName("RHipYawPitch", nao).set_angle(kin, hyp)  # the coupled motor
        plant.SetFreeBodyPose(kin, plant.GetBodyByName(nao_model.TORSO_BODY, nao),
                              RigidTransform(RotationMatrix.MakeZRotation(psi),
                                             dut.GetOutputPort("torso_target").Eval(ctx)))
        poses = plan.feet_poses(t + 0.01)
        for side, name in (("L", nao_model.LEFT_SOLE), ("R", nao_model.RIGHT_SOLE)):
            X = plant.GetFrameByName(name, nao).CalcPoseInWorld(kin)
            np.testing.assert_allclose(X.translation(), poses[side][:3], atol=1e-9)
            R = X.rotation().matrix()
            assert np.arctan2(R[1, 0], R[0, 0]) == pytest.approx(poses[side][3], abs=1e-9)
            assert abs(R[2, 2] - 1.0) < 1e-12
        checked += 1
    assert checked >= 10 and turn.yaw < -0.05 and hyp != 0.0


def _straight_route():
    """A 0.3 m straight route's footsteps (3 cm steps, ZMP 15 mm ahead, 0.2 s
    initial stand) and its plan: every yaw exactly 0."""
    walk = WalkConfig(step_length=0.03, zmp_forward_offset=0.015, initial_stand=0.2)
    rp = footsteps_along(cart_path((0.3, 0.0, 0.0),
                                   RouteConfig(waypoints=[Waypoint(forward=0.3)]),
                                   axle_x=0.0), walk, 0.3)
    return rp, FootstepPlan.from_footsteps(walk, rp.footsteps, rp.stands, rp.initial_feet,
                                           rp.t_end_walk)


def test_walking_ik_on_a_straight_route_is_the_straight_ik_bit_for_bit(nao_plant):
    """A straight route (every yaw exactly 0): ten ticks of the system give the
    same desired state, bit for bit, as on the straight FootstepPlan of the
    same footsteps (the old leg_ik path), torso yaw 0."""
    plant, nao = nao_plant
    rp, route = _straight_route()
    straight = FootstepPlan(WalkConfig(step_length=0.03, zmp_forward_offset=0.015,
                                       initial_stand=0.2, n_steps=rp.n_steps), 10.0)
    out = []
    for plan in (route, straight):
        dut = WalkingIK(plant, nao, WalkingIKConfig(), initial_com=(0.015, 0.0),
                        initial_feet=plan.feet_positions(0.0))
        ctx = dut.CreateDefaultContext()
        dut.plan_input.FixValue(ctx, plan)
        dut.com_plan_input.FixValue(ctx, [0.02, 0.01, 0.0, -0.01, 0.0, 0.0])
        dut.foot_forces_input.FixValue(ctx, [30.0, 20.0])
        for k in range(10):
            ctx.SetTime(0.3 + 0.01 * k)
            ctx.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(ctx))
        out.append(ctx.get_discrete_state(0).get_value().copy())
        assert dut.GetOutputPort("torso_yaw").Eval(ctx)[0] == 0.0
    np.testing.assert_array_equal(out[0], out[1])


@pytest.mark.parametrize("psi", [0.5, np.pi / 2, np.pi])
def test_arm_pose_does_not_drift_with_the_heading(nao_plant, psi):
    """The same stance turned about world z by ψ (soles, yaws and CoM target
    rotated together) gives the same arm joint angles as at ψ = 0 (to 1e-8
    rad), so the hands hold the handle where they held it before the turn:
    the hands' move along torso x is δ's component along the torso heading
    less δ_0's along the start heading (δ turns with the robot, δ_0 does not;
    taking δ − δ_0 along the heading moved the hands 19 mm forward over two
    90° turns)."""
    plant, nao = nao_plant
    dut, _ = _walking_ik(plant, nao)
    feet = {"L": np.array([0.03, 0.05, 0.0]), "R": np.array([0.0, -0.05, 0.0])}
    target = np.array([0.025, 0.004])
    eps = 1e-12  # a nonzero yaw takes the coupled (turning) legs
    q0, _, _ = dut.solve(target, feet, yaws={"L": eps, "R": eps}, iterations=20)
    c, s = np.cos(psi), np.sin(psi)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    feet_w = {side: rot @ p for side, p in feet.items()}
    q1, _, _ = dut.solve(rot[:2, :2] @ target, feet_w,
                         yaws={"L": psi + eps, "R": psi + eps}, iterations=20)
    arms = dut._arm_qi
    np.testing.assert_allclose(q1[arms], q0[arms], atol=1e-8)
    assert np.abs(q0[arms] - dut._q_nom[arms]).max() > 1e-3  # the hands did move


def test_hand_lead_moves_the_hands_along_the_torso_heading(nao_plant):
    """A turned stance (ψ = 90°) with ``hand_lead`` 3 mm: the hands' midpoint
    moves 3 ± 0.05 mm along the torso's heading (world y here) and less than
    0.05 mm across it, relative to the same stance without the lead; the
    whole-body CoM stays on the target (the torso takes up the arms' mass)."""
    plant, nao = nao_plant
    dut, _ = _walking_ik(plant, nao)
    psi = np.pi / 2
    feet = {"L": np.array([-0.05, 0.03, 0.0]), "R": np.array([0.05, 0.0, 0.0])}
    target = np.array([0.004, 0.025])
    yaws = {"L": psi, "R": psi}
    ctx = plant.CreateDefaultContext()

    def hands(lead):
        q, _, _ = dut.solve(target, feet, yaws=yaws, iterations=20, hand_lead=lead)
        plant.SetPositions(ctx, nao, q)
        np.testing.assert_allclose(dut.whole_body_com(q)[:2], target, atol=1e-6)
        return np.mean([plant.GetFrameByName(h, nao).CalcPoseInWorld(ctx).translation()[:2]
                        for h in (nao_model.LEFT_HAND, nao_model.RIGHT_HAND)], axis=0)

    d = hands(0.003) - hands(0.0)
    assert d[1] == pytest.approx(0.003, abs=5e-5)
    assert abs(d[0]) < 5e-5


def test_steering_one_tick_against_hand_computed_values(nao_plant):
    """One tick of the steering correction: handle yaw +0.1 rad (the cart
    turned left of the feet), integral 0.02 rad, T = 0.01 s, k_i = 2/s,
    k_p = 0.5: e = −0.1, integral 0.02 − 0.01·2·0.1 = 0.018, u = −0.05 + 0.018
    = −0.032 rad; both clamped to ±0.25 rad (a large error saturates at the
    limit)."""
    plant, nao = nao_plant
    dut, _ = _walking_ik(plant, nao)
    integral, u = dut.steering(0.02, 0.1)
    assert integral == pytest.approx(0.018, abs=1e-15)
    assert u == pytest.approx(-0.032, abs=1e-15)
    assert dut.steering(0.24, -3.0) == (0.25, 0.25)


def test_steering_spreads_the_hands_and_yaws_the_handle(nao_plant):
    """On a route's plan with ``handle_yaw`` connected and −0.1 rad read (the
    cart turned right of the feet), ten ticks steer left: u > 0 grows by the
    integral, and the commanded arms put the left hand behind the right by
    w·tan(u) in the torso frame (w the hands' distance at the holding pose,
    within 0.1 mm: the arm table is interpolated), so the handle's yaw from
    the commanded angles is +u; unconnected, the arms are the untouched ones."""
    plant, nao = nao_plant
    _, plan = _straight_route()
    states = []
    for yaw in (None, -0.1):
        dut = WalkingIK(plant, nao, WalkingIKConfig(), initial_com=(0.015, 0.0),
                        initial_feet=plan.feet_positions(0.0))
        ctx = dut.CreateDefaultContext()
        dut.plan_input.FixValue(ctx, plan)
        dut.com_plan_input.FixValue(ctx, [0.015, 0.0, 0.0, 0.0, 0.0, 0.0])
        dut.foot_forces_input.FixValue(ctx, [25.0, 25.0])
        if yaw is not None:
            dut.handle_yaw_input.FixValue(ctx, [yaw])
        for k in range(10):
            ctx.SetTime(0.01 * k)
            ctx.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(ctx))
        states.append((dut, ctx))
    (d0, c0), (d1, c1) = states
    assert d0.steer_output.Eval(c0)[0] == 0.0
    u = d1.steer_output.Eval(c1)[0]
    assert u == pytest.approx(0.05 + 0.1 * 2.0 * 0.01 * 10, abs=1e-12)
    kin = plant.CreateDefaultContext()
    hands = []
    for dut, ctx in states:
        q = dut.initial_positions()
        q_act = ctx.get_discrete_state(0).get_value()[dut._i_next]
        q[dut._act_qi] = q_act
        q[0:7] = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3]
        plant.SetPositions(kin, nao, q)
        torso = plant.GetBodyByName(nao_model.TORSO_BODY, nao).body_frame()
        hands.append([plant.GetFrameByName(n, nao).CalcPose(kin, torso).translation()
                      for n in (nao_model.LEFT_HAND, nao_model.RIGHT_HAND)])
    (l0, r0), (l1, r1) = hands
    w = float(np.hypot(*(l0 - r0)[:2]))
    assert (l1[0] - r1[0]) == pytest.approx(-w * np.tan(u), abs=1e-4)
    assert np.arctan2(-(l1[0] - r1[0]), l1[1] - r1[1]) == pytest.approx(u, abs=2e-3)
    assert (l0[0] - r0[0]) == pytest.approx(0.0, abs=1e-12)
