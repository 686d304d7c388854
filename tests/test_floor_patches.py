"""Floor patches (rectangles of the floor with a rolling coefficient of their
own) and the robot's map of them: the scenario's checks, the coefficient at a
point, the coefficient the robot believes under its planned cart, the ZMP
reference's friction offset on a patch and eq. (3) of the change estimator,
each against a hand computation."""

import math

import numpy as np
import pytest

from cartpush_drake.gait import FloorBelief, FootstepPlan, WalkConfig
from cartpush_drake.robots.cart_realism import plant_patches
from cartpush_drake.robots.floor import FloorPatch, c_rr_at
from cartpush_drake.scenario import ScenarioError, parse_scenario, robot_floor_patches
from cartpush_drake.systems.load_change_estimator import SEGMENT_SIZE, LoadChangeEstimator
from cartpush_drake.systems.mass_estimator import MassEstimatorConfig
from cartpush_drake.systems.zmp_reference import ZmpReference

G = 9.81
CARPET = FloorPatch(x_min=0.5, x_max=3.0, rolling_coefficient=0.15, name="carpet")


def _scenario(text: str):
    return parse_scenario("model: multibody\n" + text)


@pytest.mark.parametrize("text, message", [
    ("floor: {patches: [{x_min: 1.0, x_max: 0.5}]}",
     "floor.patches[0]: need x_min < x_max and y_min < y_max"),
    ("floor: {patches: [{x_min: 0.0, x_max: 1.0}, {x_min: 0.0, x_max: 1.0, "
     "rolling_coefficient: -0.1}]}", "floor.patches[1].rolling_coefficient must be >= 0"),
    ("floor: {kind: slope, slope_deg: 5.0, patches: [{x_min: 0.0, x_max: 1.0}]}",
     "floor.patches: only on a flat or carpet floor"),
])
def test_bad_patches_are_one_line_errors(text, message):
    """An empty rectangle, a negative coefficient or a patch on a ramp is a
    one-line scenario error naming the patch."""
    with pytest.raises(ScenarioError, match=message.replace("[", r"\[").replace("]", r"\]")) as e:
        _scenario(text)
    assert "\n" not in str(e.value)


def test_patches_need_the_multibody_wheels():
    """The reduced model has no wheels to put on a patch: a clear error."""
    with pytest.raises(ScenarioError, match="floor.patches need model: multibody"):
        parse_scenario("model: reduced\nprofile: paper\n"
                       "floor: {patches: [{x_min: 0.0, x_max: 1.0}]}")


def test_the_coefficient_at_a_point_is_the_last_patch_holding_it():
    """Off every patch the default; on one its coefficient, edges included;
    where two overlap the later one's."""
    rug = FloorPatch(x_min=1.0, x_max=1.5, y_min=-0.2, y_max=0.2, rolling_coefficient=0.3)
    patches = (CARPET, rug)
    assert c_rr_at(patches, 0.07, 0.2, 0.0) == 0.07
    assert c_rr_at(patches, 0.07, 0.5, 0.0) == 0.15  # the edge
    assert c_rr_at(patches, 0.07, 1.2, 0.0) == 0.3  # the rug on the carpet
    assert c_rr_at(patches, 0.07, 1.2, 0.5) == 0.15  # beside the rug
    s = _scenario("floor: {patches: [{x_min: 0.5, x_max: 3.0}]}")
    assert s.floor.c_rr_at(0.6, 0.0) == 0.15 and s.floor.c_rr_at(0.4, 0.0) == 0.07


def test_the_robot_is_given_the_map_or_not_and_the_plant_draws_its_floor():
    """``robot.floor_map`` gives the robot the patches as written (false:
    none); the simulated floor scales every coefficient by the same draw as
    the floor's own (``plant.cart.c_rr_spread``), so a rougher floor seed
    makes the patch rougher too."""
    text = "floor: {patches: [{x_min: 0.5, x_max: 3.0, rolling_coefficient: 0.15}]}\n"
    s = _scenario(text)
    assert robot_floor_patches(s) == (s.floor.patches[0],)
    assert robot_floor_patches(_scenario(text + "robot: {floor_map: false}")) == ()
    assert plant_patches(s)[0].rolling_coefficient == 0.15  # ideal plant: as written
    r = _scenario(text + "plant: {preset: realistic}\nrandom_seed: 3")
    from cartpush_drake.robots.cart_realism import plant_c_rr
    scale = plant_c_rr(r) / 0.07
    assert scale != pytest.approx(1.0)
    assert plant_patches(r)[0].rolling_coefficient == pytest.approx(0.15 * scale, rel=1e-12)


def test_the_believed_coefficient_under_the_planned_cart():
    """On the straight walk of 4 cm steps the cart frame is 0.2 m ahead of
    the mid-feet point; its axles at ±0.12 m. The ratio to mu is 1 before the
    front axle reaches the carpet at x = 0.5, (0.07 + 0.15)/2/0.07 with only
    the front wheels on it, 0.15/0.07 with all four; a yawed cart frame's
    wheels are rotated with it."""
    plan = FootstepPlan(WalkConfig(), 20.0)
    belief = FloorBelief(0.07, (CARPET,), cart_offset=0.2, wheelbase=0.24, track=0.20)
    t = np.arange(0.0, 20.0, 0.05)
    poses = belief.cart_poses(plan, t)
    assert poses[0, 0] == pytest.approx(0.2) and np.all(poses[:, 1:] == 0.0)
    x = poses[:, 0]
    r = belief.ratios(plan, t)
    np.testing.assert_allclose(r[x + 0.12 < 0.5], 1.0)
    np.testing.assert_allclose(r[(x + 0.12 >= 0.5) & (x - 0.12 < 0.5)], 0.11 / 0.07)
    np.testing.assert_allclose(r[x - 0.12 >= 0.5], 0.15 / 0.07)
    assert np.any(x - 0.12 >= 0.5) and np.any(x + 0.12 < 0.5)
    # turned by 90° at x = 0.55 the wheels sit at x 0.45 and 0.65 (the track across)
    assert belief.at(0.55, 0.0, math.pi / 2) == pytest.approx(0.11)
    assert FloorBelief(0.07).ratios(plan, t) == pytest.approx(np.ones_like(t))


def test_the_pitch_moment_weights_the_front_axle():
    """With ``pitch_ratio`` k the front axle carries 1/2 + k mu_eff of the
    weight: front wheels alone on the 0.15 carpet of a 0.07 floor give
    mu_eff = 0.11 / (1 − 0.08 k), the rear alone 0.11 / (1 + 0.08 k) (hand
    solutions of mu_eff = c_r + (1/2 + k mu_eff)(c_f − c_r)); both axles on
    one floor give that floor's coefficient whatever k."""
    k = 0.247 / 0.24
    belief = FloorBelief(0.07, (CARPET,), cart_offset=0.2, wheelbase=0.24, track=0.20,
                         pitch_ratio=k)
    front = belief.at(0.5 - 0.12 + 0.05, 0.0, 0.0)  # front axle at 0.55, rear at 0.31
    assert front == pytest.approx(0.11 / (1.0 - 0.08 * k))
    s = 0.5 + k * front
    assert front == pytest.approx(s * 0.15 + (1.0 - s) * 0.07)
    rear = belief.at(0.5 - 0.12 + 0.05, 0.0, math.pi)  # turned round: the rear on it
    assert rear == pytest.approx(0.11 / (1.0 + 0.08 * k))
    assert belief.at(2.0, 0.0, 0.3) == pytest.approx(0.15)
    assert belief.at(0.0, 0.0, 0.0) == pytest.approx(0.07)


def test_the_reference_offset_on_a_patch_of_a_straight_walk():
    """With a floor map each window sample's offset along x is
    ``κ_f o_x + (κ_f − 1) o_cart`` with κ_f the believed ratio under the planned
    cart there (the load's share scaled, the cart's own drag added as far as
    it grows), o_x before the patch; y unchanged; the hands' lead stays 0 on a
    straight walk."""
    plan = FootstepPlan(WalkConfig(), 20.0)
    belief = FloorBelief(0.07, (CARPET,), cart_offset=0.2, wheelbase=0.24, track=0.20)
    ox, oy, o_cart = 0.004, -0.001, 0.005
    dut = ZmpReference(0.01, 150, 20.0, cart_drag_offset=o_cart, floor=belief)
    ctx = dut.CreateDefaultContext()
    dut.plan_input.FixValue(ctx, plan)
    dut.zmp_offset_input.FixValue(ctx, [ox, oy])
    for t0 in (1.0, 5.0, 9.0, 12.0):
        ctx.SetTime(t0)
        w = dut.zmp_ref_window_output.Eval(ctx)
        k = int(round(t0 / 0.01)) + np.arange(151)
        ref = plan.zmp_reference(k * 0.01)
        kf = belief.ratios(plan, k * 0.01)
        np.testing.assert_allclose(w[:151], ref[:, 0] + kf * ox + (kf - 1.0) * o_cart,
                                   atol=1e-12)
        np.testing.assert_allclose(w[151:], ref[:, 1] + oy, atol=1e-15)
        assert dut.drag_lean_output.Eval(ctx)[0] == 0.0
    ctx.SetTime(1.0)
    np.testing.assert_allclose(dut.offset_output.Eval(ctx), [ox, oy], atol=1e-15)
    ctx.SetTime(15.0)  # all four wheels on the carpet
    k = 0.15 / 0.07
    np.testing.assert_allclose(dut.offset_output.Eval(ctx),
                               [k * ox + (k - 1.0) * o_cart, oy], rtol=1e-12)


def test_eq3_takes_the_patch_out_of_the_push():
    """With the cart's own 1.4 kg and a calibrated empty-cart push B at mu
    0.07, a step wholly on the carpet (C_rr 0.15) pushes 1.4·0.15 g + B −
    1.4·0.07 g: the map's ``floor_delta`` g(0.15 − 0.07) takes it out, no
    change; a 3 kg load there, (4.4·0.15 − 1.4·0.07) g + B, reads 3 kg
    exactly; without the map the empty carpet step alone reads a load."""
    B = 1.4 * 0.07 * G + 0.2
    delta = G * (0.15 - 0.07)

    def run(pushes, deltas, floor=None):
        dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes"), baseline=(B, 0.0),
                                  cart_mass=1.4, floor=floor)
        seg, out = np.zeros(SEGMENT_SIZE), np.zeros(4)
        ref = np.array([B, 1.0, 0.0, 0.0, 0.0, 0.0])
        hist = []
        for k, (f, d) in enumerate(zip(pushes, deltas, strict=True)):
            dut.close_step(f, 0.0, 0.75 * (k + 1), seg, ref, out, step=k, floor_delta=d)
            hist.append(out.copy())
        return hist

    empty_on = 1.4 * (0.15 - 0.07) * G + B
    loaded_on = (4.4 * 0.15 - 1.4 * 0.07) * G + B
    hist = run([B, B, empty_on, empty_on, loaded_on, loaded_on], [0, 0] + [delta] * 4)
    assert [h[2] for h in hist] == [0, 0, 0, 0, 1, 1]
    assert hist[-1][0] == pytest.approx(3.0, rel=1e-9)
    blind = run([B, B, empty_on, empty_on], [0.0] * 4)
    assert blind[-1][2] == 1 and blind[-1][0] == pytest.approx(1.4 * 0.08 / 0.07, rel=1e-9)
    # the step's delta from the map: the mean ratio over the step, all wheels on it late
    plan = FootstepPlan(WalkConfig(), 30.0)
    belief = FloorBelief(0.07, (CARPET,), cart_offset=0.2, wheelbase=0.24, track=0.20)
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes"), cart_mass=1.4,
                              floor=belief)
    assert dut.floor_delta(plan, 0) == 0.0
    assert dut.floor_delta(plan, len(plan.step_boundaries()) - 3) == pytest.approx(delta)
    assert LoadChangeEstimator(MassEstimatorConfig(mode="changes")).floor_delta(plan, 30) == 0.0


def _run_estimator_over_carpet(lead: float, hands: bool, cart_mass: float = 6.0):
    """The change detector's updates over a 4 cm straight walk onto the
    carpet, tick by tick, with the push of the cart's own drag on the floor
    under the true cart, ``lead`` [m] ahead of the plan's cart pose."""
    plan = FootstepPlan(WalkConfig(), 30.0)
    belief = FloorBelief(0.07, (CARPET,), cart_offset=0.2, wheelbase=0.24, track=0.20)
    B = cart_mass * 0.07 * G
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes"), baseline=(B, 0.0),
                              cart_mass=cart_mass, floor=belief, hand_to_cart=0.2)
    ctx = dut.CreateDefaultContext()
    dut.plan_input.FixValue(ctx, plan)
    dut.com_plan_input.FixValue(ctx, np.zeros(6))
    dut.compensating_input.FixValue(ctx, [0.0])
    ticks = np.arange(1, 2500) * 0.01
    poses = belief.cart_poses(plan, ticks)
    for t, (x, y, yaw) in zip(ticks, poses, strict=True):
        ctx.SetTime(t)
        true_x = x + lead
        dut.force_estimate_input.FixValue(
            ctx, [B + cart_mass * G * (belief.at(true_x, y, yaw) - 0.07), 0.0])
        if hands:
            dut.hand_position_input.FixValue(ctx, [true_x - 0.2, y])
        ctx.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(ctx))
    return dut.change_count_output.Eval(ctx)[0], dut.mass_estimate_output.Eval(ctx)[0]


def test_the_measured_hands_place_the_cart_and_edge_steps_are_not_judged():
    """A heavy cart (6 kg of its own, no load) rolled onto the carpet 3 cm
    ahead of the plan's cart pose, as the compensation's lean puts it: placed
    by the measured hands (``hand_position``, 0.2 m behind the cart frame)
    the carpet's drag is taken out and the steps across the edges are not
    judged, so nothing is detected and the estimate stays 0; placed by the
    plan (the input unconnected) the late edges read as load changes (each
    taken back a step later)."""
    changes, mass = _run_estimator_over_carpet(0.03, hands=True)
    assert changes == 0 and mass == 0.0
    changes, mass = _run_estimator_over_carpet(0.03, hands=False)
    assert changes >= 2
