"""NAO standing, holding the cart (diagrams/standing.py): the push reaches the
hands, the weight the FSRs."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import PUSH_N, run_standing_scene

from cartpush_drake.diagrams.standing import build_standing_scene

HANDLE_CHAIN_WEIGHT = 3 * 0.005 * 9.81  # [N], hangs on the hands


@pytest.fixture(scope="module")
def unpushed():
    """The scene without push."""
    return run_standing_scene(0.0)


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
