"""KinematicCom.measure against the per-joint implementation it replaced."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix

from cartpush_drake.robots import nao as nao_model
from cartpush_drake.systems.kinematic_com import KinematicCom


def _measure_per_joint(kcom, plant, nao, joint_positions, quaternion_wxyz, f):
    """The previous measure(): set_angle per joint, SetFreeBodyPose, site by site."""
    ctx = plant.CreateDefaultContext()
    for joint, angle in zip(kcom._joints, joint_positions, strict=True):
        joint.set_angle(ctx, float(angle))
    q = np.asarray(quaternion_wxyz, dtype=float)
    R = RotationMatrix(Quaternion(q / np.linalg.norm(q)))
    plant.SetFreeBodyPose(ctx, kcom._torso, RigidTransform(R, np.zeros(3)))
    c = plant.CalcCenterOfMassPositionInWorld(ctx, [nao])
    X_L = kcom._soles[0].CalcPoseInWorld(ctx)
    X_R = kcom._soles[1].CalcPoseInWorld(ctx)
    total = float(f.sum())
    p = np.zeros(3)
    for k, (x, y) in enumerate(nao_model.FSR_POSITIONS[n] for n in nao_model.FSR_NAMES):
        p += f[k] * ((X_L if k < 4 else X_R) @ np.array([x, y, 0.0]))
    p /= total
    w = min(max(float(f[:4].sum()) / total, 0.0), 1.0)
    z_s = w * X_L.translation()[2] + (1.0 - w) * X_R.translation()[2]
    z_h = 0.5 * sum(h.CalcPoseInWorld(ctx).translation()[2] for h in kcom._hands)
    return c, p[:2], z_s, z_h - z_s


def test_measure_equals_the_per_joint_form_bit_for_bit(nao_plant):
    """For 100 random encoder vectors, IMU quaternions (unnormalised) and FSR
    readings (one foot or both loaded), measure() returns exactly the CoM,
    ZMP, support height and hand height of the per-joint implementation; None
    below min_load."""
    plant, nao = nao_plant
    kcom = KinematicCom(plant, nao)
    rng = np.random.default_rng(5)
    for i in range(100):
        angles = rng.uniform(-0.5, 0.5, len(nao_model.JOINT_NAMES))
        q = np.array([1.0, 0.0, 0.0, 0.0]) + 0.1 * rng.normal(size=4)
        f = rng.uniform(0.0, 15.0, 8)
        if i % 3 == 1:
            f[4:] = 0.0  # left foot only
        got = kcom.measure(angles, q, f)
        want = _measure_per_joint(kcom, plant, nao, angles, q, f)
        for a, b in zip(got, want, strict=True):
            assert np.array_equal(a, b)
    assert kcom.measure(angles, q, np.full(8, 0.5)) is None  # 4 N < min_load 5 N


def test_hand_position_is_placed_like_the_com(nao_plant):
    """One update with random encoders, IMU and FSRs: ``hand_position`` is
    zmp_measured + (h − p)_xy, h the hand points' midpoint and p the FSR ZMP
    of the per-joint implementation's level frame (within 1e-12 m), the same
    placement as ``com_measured``'s (c − p)."""
    plant, nao = nao_plant
    kcom = KinematicCom(plant, nao)
    rng = np.random.default_rng(11)
    angles = rng.uniform(-0.4, 0.4, len(nao_model.JOINT_NAMES))
    q = np.array([1.0, 0.02, -0.03, 0.01])
    f = rng.uniform(2.0, 12.0, 8)
    zmp = np.array([0.31, -0.02])
    ctx = kcom.CreateDefaultContext()
    kcom.joint_positions_input.FixValue(ctx, angles)
    kcom.imu_orientation_input.FixValue(ctx, q)
    kcom.imu_linear_acceleration_input.FixValue(ctx, [0.0, 0.0, 9.81])
    kcom.fsr_forces_input.FixValue(ctx, f)
    kcom.zmp_measured_input.FixValue(ctx, zmp)
    ctx.SetDiscreteState(kcom.EvalUniquePeriodicDiscreteUpdate(ctx))
    c, p, _, _ = _measure_per_joint(kcom, plant, nao, angles, q, f)
    pctx = plant.CreateDefaultContext()
    for joint, angle in zip(kcom._joints, angles, strict=True):
        joint.set_angle(pctx, float(angle))
    R = RotationMatrix(Quaternion(q / np.linalg.norm(q)))
    plant.SetFreeBodyPose(pctx, kcom._torso, RigidTransform(R, np.zeros(3)))
    h = 0.5 * sum(fr.CalcPoseInWorld(pctx).translation() for fr in kcom._hands)
    np.testing.assert_allclose(kcom.hand_position_output.Eval(ctx), zmp + h[:2] - p,
                               atol=1e-12)
    np.testing.assert_allclose(kcom.com_measured_output.Eval(ctx)[:2], zmp + c[:2] - p,
                               atol=1e-12)


def _handle_yaw(kcom, angles, yaw_imu):
    ctx = kcom.CreateDefaultContext()
    kcom.joint_positions_input.FixValue(ctx, angles)
    kcom.imu_orientation_input.FixValue(ctx, [np.cos(yaw_imu / 2), 0.0, 0.0,
                                              np.sin(yaw_imu / 2)])
    kcom.imu_linear_acceleration_input.FixValue(ctx, [0.0, 0.0, 9.81])
    kcom.fsr_forces_input.FixValue(ctx, np.full(8, 6.0))
    kcom.zmp_measured_input.FixValue(ctx, [0.0, 0.0])
    ctx.SetDiscreteState(kcom.EvalUniquePeriodicDiscreteUpdate(ctx))
    return float(kcom.handle_yaw_output.Eval(ctx)[0])


def test_handle_yaw_from_the_encoders(nao_plant):
    """``handle_yaw`` at the handle-holding pose is 0 (the arms mirrored, to
    1e-12 rad) whatever the IMU's yaw; with the arms of WalkingIK's table
    moving the left hand 10 mm back and the right 10 mm forward along torso x
    it is atan(20 mm / w) (w the hands' distance, within 1e-4 rad), the same
    at IMU yaws 0 and 1.2 rad (1e-12): the IMU's yaw cancels against the soles'."""
    from cartpush_drake.systems.walking_ik import WalkingIK, WalkingIKConfig

    plant, nao = nao_plant
    kcom = KinematicCom(plant, nao)
    cfg = WalkingIKConfig()
    feet = {"L": (0.0, 0.05, 0.0), "R": (0.0, -0.05, 0.0)}
    wik = WalkingIK(plant, nao, cfg, initial_com=(0.015, 0.0), initial_feet=feet)
    q = wik.initial_positions()
    names = list(nao_model.JOINT_NAMES)
    qi = {n: plant.GetJointByName(n, nao).position_start() - 7 for n in names}
    nominal = np.array([q[7 + qi[n]] for n in names])
    assert abs(_handle_yaw(kcom, nominal, 0.0)) < 1e-12
    assert abs(_handle_yaw(kcom, nominal, 1.2)) < 1e-12
    q[wik._arm_qi] = wik._arm_angles(0.0, 0.01)
    spread = np.array([q[7 + qi[n]] for n in names])
    kin = plant.CreateDefaultContext()
    plant.SetPositions(kin, nao, wik.initial_positions())
    h_l, h_r = (plant.GetFrameByName(n, nao).CalcPoseInWorld(kin).translation()
                for n in (nao_model.LEFT_HAND, nao_model.RIGHT_HAND))
    w = float(np.hypot(*(h_l - h_r)[:2]))
    got = _handle_yaw(kcom, spread, 0.0)
    assert got == pytest.approx(np.arctan(0.02 / w), abs=1e-4)
    assert _handle_yaw(kcom, spread, 1.2) == pytest.approx(got, abs=1e-12)
