"""NAO standing, holding the cart: the push reaches the hands, the weight the FSRs."""

from __future__ import annotations

import numpy as np
import pytest

from cartpush_drake.diagrams.standing import build_standing_scene, fsr_normal_sum
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.systems.hand_force import (
    hand_forces_on_cart_W,
    handle_force_on_chassis_W,
)

PUSH_N = 2.0  # [N], along world +x on the chassis
HANDLE_CHAIN_WEIGHT = 3 * 0.005 * 9.81  # [N], hangs on the hands


def _run(push_N: float, duration: float = 2.0, window: float = 0.5) -> dict:
    """Simulates the standing scene; means over the last ``window`` s, 10 ms ticks."""
    scene = build_standing_scene(push_N=push_N)
    sim, plant, ctx = scene.simulator, scene.plant, scene.plant_context
    sim.Initialize()
    torso = plant.GetBodyByName(nao_model.TORSO_BODY, scene.nao)
    log = {"hands": [], "handle": [], "fsr": [], "torso_z": [], "sensor": []}
    sensor = scene.hand_force_sensor
    sensor_ctx = sensor.GetMyContextFromRoot(sim.get_context())
    for t in np.arange(0.01, duration + 1e-9, 0.01):
        sim.AdvanceTo(t)
        if t > duration - window:
            log["hands"].append(hand_forces_on_cart_W(plant, ctx, scene.nao))
            log["handle"].append(handle_force_on_chassis_W(plant, ctx, scene.cart))
            log["fsr"].append(fsr_normal_sum(plant, ctx, scene.nao))
            log["sensor"].append(np.concatenate([
                sensor.GetOutputPort("F_Hands_W").Eval(sensor_ctx),
                sensor.GetOutputPort("F_Handle_W").Eval(sensor_ctx)]))
        log["torso_z"].append(plant.EvalBodyPoseInWorld(ctx, torso).translation()[2])
    X_WC = plant.EvalBodyPoseInWorld(ctx, scene.cart.chassis)
    return {
        "hands": np.mean(log["hands"], axis=0),  # (2, 3)
        "sensor": np.mean(log["sensor"], axis=0),  # (9,) left, right, handle
        "handle": np.mean(log["handle"], axis=0),
        "fsr": float(np.mean(log["fsr"])),
        "torso_z_min": float(np.min(log["torso_z"])),
        "weight": float(plant.CalcTotalMass(ctx, [scene.nao]) * 9.81),
        "cart_dx": float(X_WC.translation()[0] - scene.X_WC.translation()[0]),
        "hand_z": scene.hand_points_W[:, 2],
    }


@pytest.fixture(scope="module")
def pushed():
    """The scene with a constant 2 N push on the cart."""
    return _run(PUSH_N)


@pytest.fixture(scope="module")
def unpushed():
    """The scene without push."""
    return _run(0.0)


def test_handle_at_hand_height():
    """The hands sit 0.247 m high in the arms-forward stance (ShoulderPitch 0.8)."""
    scene = build_standing_scene()
    np.testing.assert_allclose(scene.hand_points_W[:, 2], 0.2474, atol=5e-4)
    X_WH = scene.plant.EvalBodyPoseInWorld(scene.plant_context, scene.cart.handle)
    assert X_WH.translation()[2] == pytest.approx(scene.hand_points_W[0, 2], abs=1e-9)
    assert X_WH.translation()[0] == pytest.approx(scene.hand_points_W[0, 0], abs=1e-9)


def test_hand_force_equals_push(pushed):
    """Both hands together hold the 2 N push: Σ F_x = −2 N within 2 % (−1.997).

    The same force is read on the cart side (handle joint reaction), the two hands
    share it equally, the robot stands (torso ≥ 0.30 m) and the cart moves < 1 mm.
    """
    total = pushed["hands"].sum(axis=0)
    assert total[0] == pytest.approx(-PUSH_N, rel=0.02)
    assert pushed["handle"][0] == pytest.approx(-PUSH_N, rel=0.02)
    assert pushed["handle"][0] == pytest.approx(total[0], abs=1e-3)
    assert pushed["hands"][0, 0] == pytest.approx(pushed["hands"][1, 0], rel=0.02)
    assert abs(total[1]) < 1e-3
    assert pushed["torso_z_min"] > 0.30
    assert abs(pushed["cart_dx"]) < 1e-3


def test_hand_force_sensor_system(pushed):
    """HandForceSensor's outputs equal the functions' values at the same instant
    (within 1e-9 N): both read the plant's reaction forces at that time."""
    np.testing.assert_allclose(pushed["sensor"][:6], pushed["hands"].ravel(),
                               atol=1e-9)
    np.testing.assert_allclose(pushed["sensor"][6:], pushed["handle"], atol=1e-9)
    assert pushed["sensor"][0] + pushed["sensor"][3] == pytest.approx(-PUSH_N,
                                                                      rel=0.02)


def test_coupling_carries_no_vertical_load(pushed, unpushed):
    """The FSRs carry NAO's whole weight (52.05 N) within 2 % (measured 52.19 N).

    The only vertical hand force is the handle chain's own weight (3 × 5 g,
    +0.147 N, which the FSRs therefore also carry); the cart carries nothing of
    the robot, with or without the push.
    """
    for run in (pushed, unpushed):
        assert run["weight"] == pytest.approx(52.05, abs=0.01)
        assert run["fsr"] == pytest.approx(run["weight"], rel=0.02)
        assert run["fsr"] == pytest.approx(run["weight"] + HANDLE_CHAIN_WEIGHT,
                                           abs=0.05)
        hand_z = run["hands"].sum(axis=0)[2]
        assert hand_z == pytest.approx(HANDLE_CHAIN_WEIGHT, abs=0.01)
        assert abs(run["handle"][2]) < 1e-4  # the prismatic z passes nothing


def test_no_push_no_hand_force(unpushed):
    """Without a push the hands' x force is ≈ 0 (< 0.02 N) and the cart stays."""
    assert abs(unpushed["hands"].sum(axis=0)[0]) < 0.02
    assert abs(unpushed["cart_dx"]) < 1e-3


def test_attach_hands_call_forms():
    """Both attach_hands forms add 2 ball constraints tying the same points."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import MultibodyPlant

    from cartpush_drake.robots.cart import CartConfig, add_cart, attach_hands

    p_W = [np.array([0.145, 0.109, 0.247]), np.array([0.145, -0.109, 0.247])]
    X_WC = RigidTransform([0.345, 0.0, 0.0])
    counts = []
    for legacy in (False, True):
        plant = MultibodyPlant(1e-3)
        nao = nao_model.add_nao(plant)
        cart = add_cart(plant, CartConfig())
        n0 = plant.num_constraints()
        if legacy:
            hands = [plant.GetBodyByName(n, nao)
                     for n in (nao_model.LEFT_HAND, nao_model.RIGHT_HAND)]
            attach_hands(plant, cart, hands, [np.zeros(3)] * 2, p_W, X_WC)
        else:
            attach_hands(plant, nao, cart, p_W, X_WC)
        counts.append(plant.num_constraints() - n0)
    assert counts == [2, 2]
