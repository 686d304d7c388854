"""Leg IK with the coupled HipYawPitch (turning), checked by the plant's forward kinematics."""

import itertools
import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.leg_ik import (
    FOOT_HEIGHT,
    THIGH_LENGTH,
    TIBIA_LENGTH,
    hip_offset,
    leg_ik,
    stand_sole_position,
)
from cartpush_drake.robots.turn_ik import (
    LEG_JOINTS_YAW,
    LEG_LIMITS,
    feet_yaw_range,
    leg_fk_yaw,
    leg_ik_yaw,
    legs_ik_coupled,
)

SIGN = {"L": 1.0, "R": -1.0}


def _sole_frame(plant, nao, side):
    return plant.GetFrameByName(nao_model.LEFT_SOLE if side == "L"
                                else nao_model.RIGHT_SOLE, nao)


def _set_leg(plant, nao, ctx, side, angles):
    """Sets one leg's six joints; the coupler's follower RHipYawPitch (and its
    leader) get the same θ, as the coupler constraint RHipYawPitch = LHipYawPitch
    holds them."""
    for name, a in zip(LEG_JOINTS_YAW[side], angles, strict=True):
        plant.GetJointByName(name, nao).set_angle(ctx, a)
    for name in nao_model.COUPLED_JOINTS:
        plant.GetJointByName(name, nao).set_angle(ctx, angles[0])


def _pose_errors(X, p, yaw):
    """(position error [m], yaw error, |roll|, |pitch| [rad]) of pose X vs (p, yaw)."""
    rpy = RollPitchYaw(X.rotation())
    dyaw = (rpy.yaw_angle() - yaw + math.pi) % (2 * math.pi) - math.pi
    return (float(np.abs(X.translation() - np.asarray(p)).max()), abs(dyaw),
            abs(rpy.roll_angle()), abs(rpy.pitch_angle()))


def _grid(side):
    """Sole targets around the nominal stand: x ±4 cm, y ±1.5 cm, two heights,
    sole yaws from 0.4 rad inwards to 0.7 rad outwards (mirrored on the right)."""
    s = SIGN[side]
    base = stand_sole_position(side)
    for dx, dy, z, yaw in itertools.product(
            (-0.04, 0.0, 0.04), (-0.015, 0.0, 0.015), (-0.30, -0.27),
            (-0.4, -0.2, 0.0, 0.2, 0.45, 0.7)):
        yield np.array([base[0] + dx, base[1] + s * dy, z]), s * yaw


def test_coupler_and_limits_as_modelled(nao_plant):
    """The plant has one constraint (the HipYawPitch coupler), and LEG_LIMITS equal the
    plant's position limits of the 12 leg joints; the HipYawPitch range is the
    published −65.62° .. 42.44° (± 0.01°)."""
    plant, nao = nao_plant
    assert plant.num_constraints() == 1  # the RHipYawPitch <mimic> coupler
    for side in ("L", "R"):
        for name, (lo, hi) in zip(LEG_JOINTS_YAW[side], LEG_LIMITS[side], strict=True):
            joint = plant.GetJointByName(name, nao)
            assert (joint.position_lower_limits()[0],
                    joint.position_upper_limits()[0]) == (lo, hi), name
        lo, hi = LEG_LIMITS[side][0]
        assert (math.degrees(lo), math.degrees(hi)) == pytest.approx((-65.62, 42.44),
                                                                     abs=0.01)


def test_leg_ik_yaw_on_target_by_plant_fk(nao_plant):
    """A grid of 108 sole targets per leg (positions around the stand, yaws
    −0.4 .. 0.7 rad): the plant's FK puts the sole at the target position
    (< 1e-12 m), at the target yaw and with zero roll and pitch (< 1e-12 rad);
    the module's own FK (leg_fk_yaw) agrees with the plant (< 1e-12)."""
    plant, nao = nao_plant
    ctx = plant.CreateDefaultContext()
    torso = plant.GetFrameByName(nao_model.TORSO_BODY, nao)
    worst = np.zeros(4)
    count = 0
    for side in ("L", "R"):
        sole = _sole_frame(plant, nao, side)
        for p, yaw in _grid(side):
            angles = leg_ik_yaw(p, yaw, side)
            _set_leg(plant, nao, ctx, side, angles)
            X = sole.CalcPose(ctx, torso)
            worst = np.maximum(worst, _pose_errors(X, p, yaw))
            p_fk, R_fk = leg_fk_yaw(angles, side)
            assert np.abs(p_fk - X.translation()).max() < 1e-12
            assert np.abs(R_fk - X.rotation().matrix()).max() < 1e-12
            assert angles[3] >= 0.0  # the knee never bends backwards
            count += 1
    assert count == 216
    assert worst[0] < 1e-12
    assert worst[1:].max() < 1e-12


def test_yaw_zero_equals_leg_ik():
    """With yaw = 0, 400 random targets (both legs, the region of test_leg_ik;
    leg_ik checks no limits, so neither does this comparison): HipYawPitch = 0
    and the other five angles equal leg_ik's (< 1e-12 rad)."""
    rng = np.random.default_rng(3)
    for side in ("L", "R"):
        for _ in range(200):
            p = np.array([rng.uniform(-0.06, 0.06),
                          SIGN[side] * 0.05 + rng.uniform(-0.02, 0.02),
                          rng.uniform(-0.31, -0.25)])
            angles = leg_ik_yaw(p, 0.0, side, check_limits=False)
            assert angles[0] == pytest.approx(0.0, abs=1e-12)
            assert angles[1:] == pytest.approx(leg_ik(p, side), abs=1e-12)


@pytest.mark.parametrize("side", ["L", "R"])
def test_pure_yaw_closed_form(side):
    """A leg turned as a whole (thigh and tibia in their θ = 0 plane, knee
    0.3 / 0.7 / 1.1 rad, sole yaw −0.5 .. 0.5 rad): θ = −σ atan(√2 tan ψ),
    HipRoll = σ (π/4 − asin(cos ψ / √2)), HipPitch = σ atan(sin ψ), AnklePitch =
    −knee, AnkleRoll = 0 (< 1e-12 rad), σ = ±1 for the left / right leg."""
    s = SIGN[side]
    for knee in (0.3, 0.7, 1.1):
        # the hip centre seen from the ankle, in the sole frame (thigh vertical)
        v = np.array([TIBIA_LENGTH * math.sin(knee), 0.0,
                      THIGH_LENGTH + TIBIA_LENGTH * math.cos(knee)])
        for psi in np.linspace(-0.5, 0.5, 11):
            Rz = RotationMatrix.MakeZRotation(psi).matrix()
            p = hip_offset(side) - Rz @ v - np.array([0.0, 0.0, FOOT_HEIGHT])
            expected = (-s * math.atan(math.sqrt(2.0) * math.tan(psi)),
                        s * (math.pi / 4 - math.asin(math.cos(psi) / math.sqrt(2.0))),
                        s * math.atan(math.sin(psi)), knee, -knee, 0.0)
            assert leg_ik_yaw(p, psi, side) == pytest.approx(expected, abs=1e-12)


def test_mirrored_legs_are_symmetric():
    """200 random targets: the right leg at (x, −y, z) with yaw −ψ has the left
    leg's angles at (x, y, z), ψ with HipRoll and AnkleRoll negated and the same
    HipYawPitch (< 1e-12 rad)."""
    rng = np.random.default_rng(4)
    for _ in range(200):
        p = np.array([rng.uniform(-0.05, 0.05), 0.05 + rng.uniform(-0.015, 0.015),
                      rng.uniform(-0.30, -0.26)])
        psi = rng.uniform(-0.4, 0.8)
        th, hr, hp, kn, ap, ar = leg_ik_yaw(p, psi, "L")
        right = leg_ik_yaw(p * np.array([1.0, -1.0, 1.0]), -psi, "R")
        assert right == pytest.approx((th, -hr, hp, kn, ap, -ar), abs=1e-12)


def _world_soles(p_WT, heading, yaw_L, yaw_R, dx):
    """Soles in world: the stand's sole positions turned by ``heading`` about the
    torso, the left one ``dx`` ahead and the right one ``dx`` behind."""
    R = RotationMatrix.MakeZRotation(heading).matrix()
    p_WL = p_WT + R @ (stand_sole_position("L") + np.array([dx, 0.0, 0.0]))
    p_WR = p_WT + R @ (stand_sole_position("R") - np.array([dx, 0.0, 0.0]))
    return p_WL, yaw_L, p_WR, yaw_R


#: (heading, left yaw, right yaw, dx): feet opening, closing, turning in place,
#: one foot ahead, and a heading across ±π.
COUPLED_CASES = [(0.0, 0.3, -0.3, 0.0), (0.7, 1.0, 0.4, 0.0), (-0.2, -0.5, 0.1, 0.04),
                 (0.3, 0.8, -0.2, 0.03), (1.2, 1.0, 1.5, -0.03),
                 (3.1, 3.4, 2.9, 0.02)]


@pytest.mark.parametrize("heading, yaw_L, yaw_R, dx", COUPLED_CASES)
def test_coupled_solver_by_plant_fk(nao_plant, heading, yaw_L, yaw_R, dx):
    """Both soles in world with the torso at a given position: the solver's torso
    yaw gives both legs the same HipYawPitch (exactly: right[0] == left[0], and
    the right leg's own solution within 1e-12 rad of it); with the torso at that
    pose the plant's FK puts both soles on target (< 1e-12 m, yaw, roll and
    pitch < 1e-12 rad)."""
    plant, nao = nao_plant
    ctx = plant.CreateDefaultContext()
    p_WT = np.array([0.4, -0.2, 0.31])
    p_WL, yaw_L, p_WR, yaw_R = _world_soles(p_WT, heading, yaw_L, yaw_R, dx)
    sol = legs_ik_coupled(p_WL, yaw_L, p_WR, yaw_R, p_WT)
    assert sol.right[0] == sol.left[0]
    X_WT = RigidTransform(RotationMatrix.MakeZRotation(sol.torso_yaw), p_WT)
    X_TW = X_WT.inverse()
    own_right = leg_ik_yaw(X_TW @ p_WR, yaw_R - sol.torso_yaw, "R")
    assert own_right == pytest.approx(sol.right, abs=1e-12)
    plant.SetFreeBodyPose(ctx, plant.GetBodyByName(nao_model.TORSO_BODY, nao), X_WT)
    _set_leg(plant, nao, ctx, "L", sol.left)
    _set_leg(plant, nao, ctx, "R", sol.right)
    for side, p, yaw in (("L", p_WL, yaw_L), ("R", p_WR, yaw_R)):
        errors = _pose_errors(_sole_frame(plant, nao, side).CalcPoseInWorld(ctx), p, yaw)
        assert errors[0] < 1e-12, side
        assert max(errors[1:]) < 1e-12, side


def test_coupled_torso_yaw_vs_mean():
    """Mirrored soles (no foot ahead): the torso yaw is the mean of the feet yaws
    (< 1e-12 rad). One foot 4 cm ahead and the other 4 cm behind with the feet
    0.4 rad apart: the mean would leave the two legs' θ more than 1e-3 rad apart;
    the solver's torso yaw is more than 1e-3 rad off the mean and makes them equal
    (< 1e-12 rad)."""
    p_WT = np.array([0.0, 0.0, 0.31])
    for heading, yl, yr in ((0.0, 0.3, -0.3), (0.5, 0.9, 0.1), (-1.05, -0.8, -1.3)):
        sol = legs_ik_coupled(*_world_soles(p_WT, heading, yl, yr, 0.0), p_WT)
        assert sol.torso_yaw == pytest.approx(heading, abs=1e-12)
        assert sol.torso_yaw == pytest.approx(0.5 * (yl + yr), abs=1e-12)
    p_WL, yl, p_WR, yr = _world_soles(p_WT, 0.2, 0.4, 0.0, 0.04)
    mean = 0.5 * (yl + yr)

    def theta(p_W, yaw, side, torso_yaw):
        p_T = RotationMatrix.MakeZRotation(-torso_yaw).matrix() @ (p_W - p_WT)
        return leg_ik_yaw(p_T, yaw - torso_yaw, side)[0]

    assert abs(theta(p_WL, yl, "L", mean) - theta(p_WR, yr, "R", mean)) > 1e-3
    sol = legs_ik_coupled(p_WL, yl, p_WR, yr, p_WT)
    assert abs(sol.torso_yaw - mean) > 1e-3
    assert abs(theta(p_WR, yr, "R", sol.torso_yaw) - sol.left[0]) < 1e-12


def test_feet_yaw_range_at_the_stand():
    """In the nominal stand the feet open up to 115.25° and close to −65.54°
    (± 0.01°) apart; at both ends the HipYawPitch is at its limit (lower when
    opening, upper when closing, < 1e-8 rad) and just beyond either end the
    request raises a ValueError naming LHipYawPitch."""
    closing, opening = feet_yaw_range()
    assert math.degrees(opening) == pytest.approx(115.25, abs=0.01)
    assert math.degrees(closing) == pytest.approx(-65.54, abs=0.01)
    lo, hi = LEG_LIMITS["L"][0]
    p = stand_sole_position("L")
    assert leg_ik_yaw(p, 0.5 * opening, "L")[0] == pytest.approx(lo, abs=1e-8)
    assert leg_ik_yaw(p, 0.5 * closing, "L")[0] == pytest.approx(hi, abs=1e-8)
    for half in (0.5 * opening + 1e-6, 0.5 * closing - 1e-6):
        with pytest.raises(ValueError, match="LHipYawPitch"):
            leg_ik_yaw(p, half, "L")


def test_out_of_reach_and_beyond_limits_raise():
    """ValueErrors: a sole below the straight leg, a sole at the hip, a yaw
    beyond the HipYawPitch range on either leg (unless limits are not checked,
    then θ is beyond the limit), a bad side; for the coupled solver, soles out
    of reach and feet yawed 2.2 rad apart."""
    p = stand_sole_position("L")
    with pytest.raises(ValueError, match="out of reach"):
        leg_ik_yaw([0.0, 0.05, -0.40], 0.2, "L")
    with pytest.raises(ValueError, match="too close"):
        leg_ik_yaw(hip_offset("R") - [0.0, 0.0, FOOT_HEIGHT], 0.0, "R")
    with pytest.raises(ValueError, match="LHipYawPitch"):
        leg_ik_yaw(p, -0.7, "L")
    with pytest.raises(ValueError, match="RHipYawPitch"):
        leg_ik_yaw(p * np.array([1.0, -1.0, 1.0]), 0.7, "R")
    assert leg_ik_yaw(p, -0.7, "L", check_limits=False)[0] > LEG_LIMITS["L"][0][1]
    with pytest.raises(ValueError, match="side"):
        leg_ik_yaw(p, 0.0, "X")
    p_WT = np.array([0.0, 0.0, 0.40])
    with pytest.raises(ValueError, match="out of reach"):
        legs_ik_coupled(*_world_soles(np.array([0.0, 0.0, 0.31]), 0.0, 0.1, -0.1, 0.0),
                        p_WT)
    p_WT = np.array([0.0, 0.0, 0.31])
    with pytest.raises(ValueError, match="HipYawPitch"):
        legs_ik_coupled(*_world_soles(p_WT, 0.0, 1.1, -1.1, 0.0), p_WT)


def test_straighten_meets_a_sole_beyond_reach_with_a_straight_knee():
    """``straighten=True`` (the walking IK's): a sole 1 cm beyond the straight
    leg gives a straight knee (0 rad within 1e-12) instead of the ValueError,
    and the same torso yaw and legs as without it where the soles are in
    reach (bit for bit)."""
    import numpy as np

    from cartpush_drake.robots.turn_ik import legs_ik_coupled

    p_t = np.array([0.0, 0.0, 0.3128])
    near = legs_ik_coupled(np.array([0.01, 0.05, 0.0]), 0.1, np.array([-0.01, -0.05, 0.0]),
                           0.1, p_t, check_limits=False)
    same = legs_ik_coupled(np.array([0.01, 0.05, 0.0]), 0.1, np.array([-0.01, -0.05, 0.0]),
                           0.1, p_t, check_limits=False, straighten=True)
    assert near.torso_yaw == same.torso_yaw and tuple(near.left) == tuple(same.left)
    far = np.array([0.0, 0.05, 0.3128 - 0.2029 - 0.0455 - 0.085 - 0.01 - 0.2])
    with pytest.raises(ValueError, match="out of reach"):
        legs_ik_coupled(far, 0.1, np.array([0.0, -0.05, 0.0]), 0.1, p_t, check_limits=False)
    sol = legs_ik_coupled(far, 0.1, np.array([0.0, -0.05, 0.0]), 0.1, p_t,
                          check_limits=False, straighten=True)
    assert abs(sol.left[3]) < 1e-12
