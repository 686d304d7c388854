"""Closed-form leg IK, checked by the plant's forward kinematics."""

import numpy as np
import pytest

from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.leg_ik import LEG_JOINTS, leg_fk, leg_ik, stand_sole_position


def _sole_in_torso(plant, nao, ctx, side):
    sole = nao_model.LEFT_SOLE if side == "L" else nao_model.RIGHT_SOLE
    return plant.GetFrameByName(sole, nao).CalcPose(
        ctx, plant.GetFrameByName(nao_model.TORSO_BODY, nao))


def test_leg_ik_is_exact_by_plant_fk(nao_plant):
    """400 random reachable sole targets: the plant's FK puts the sole there
    (error < 1e-12 m) with the sole parallel to the torso."""
    plant, nao = nao_plant
    ctx = plant.CreateDefaultContext()
    rng = np.random.default_rng(1)
    worst_p, worst_R = 0.0, 0.0
    for side, sy in (("L", 1.0), ("R", -1.0)):
        for _ in range(200):
            p = np.array([rng.uniform(-0.06, 0.06),
                          sy * 0.05 + rng.uniform(-0.03, 0.03),
                          rng.uniform(-0.31, -0.25)])
            angles = leg_ik(p, side)
            for name, a in zip(LEG_JOINTS[side], angles, strict=True):
                plant.GetJointByName(name, nao).set_angle(ctx, a)
            X = _sole_in_torso(plant, nao, ctx, side)
            worst_p = max(worst_p, float(np.abs(X.translation() - p).max()))
            worst_R = max(worst_R, float(np.abs(X.rotation().matrix()
                                                - np.eye(3)).max()))
            assert np.allclose(leg_fk(angles, side), p, atol=1e-12)
            assert angles[2] >= 0.0  # the knee never bends backwards
    assert worst_p < 1e-12
    assert worst_R < 1e-12


def test_leg_ik_nominal_stand():
    """The stand (hip −0.45, knee 0.9, ankle −0.45) puts the sole 0.31281 m
    below the torso; the IK recovers those angles."""
    p = stand_sole_position("L")
    assert p[2] == pytest.approx(-0.31281, abs=1e-5)
    hr, hp, kn, ap, ar = leg_ik(p, "L")
    assert (hr, hp, kn, ap, ar) == pytest.approx((0.0, -0.45, 0.9, -0.45, 0.0),
                                                 abs=1e-12)


def test_leg_ik_out_of_reach_straightens_knee():
    """A target below the straight leg gives knee = 0 (clamped, no NaN)."""
    angles = leg_ik([0.0, 0.05, -0.40], "L")
    assert angles[2] == pytest.approx(0.0, abs=1e-9)
    assert np.all(np.isfinite(angles))
