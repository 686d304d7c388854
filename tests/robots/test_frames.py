"""LevelPose: the one-call scratch pose equals the per-joint path it replaced."""

from __future__ import annotations

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix

from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.frames import LevelPose, nao_frames


def test_level_pose_matches_set_angle_and_free_body_pose(nao_plant):
    """For 200 random torso orientations (quaternions of any norm, near
    identity and far from it) and joint angles, ``LevelPose.set`` leaves the
    same 33 NAO positions, bit for bit, as ``joint.set_angle`` per joint and
    ``SetFreeBodyPose(torso, RigidTransform(R, 0))``, and the same sole and
    CoM kinematics."""
    plant, nao = nao_plant
    frames = nao_frames(plant, nao)
    pose = LevelPose(plant, nao, frames)
    old, new = plant.CreateDefaultContext(), plant.CreateDefaultContext()
    rng = np.random.default_rng(3)
    for i in range(200):
        q = rng.normal(size=4) * rng.uniform(0.5, 2.0)
        if i % 2:
            q = np.array([1.0, 0.0, 0.0, 0.0]) + 0.05 * rng.normal(size=4)
        R = RotationMatrix(Quaternion(q / np.linalg.norm(q)))
        angles = rng.uniform(-1.0, 1.0, size=len(nao_model.JOINT_NAMES))
        for joint, a in zip(frames.joints, angles, strict=True):
            joint.set_angle(old, float(a))
        plant.SetFreeBodyPose(old, frames.torso, RigidTransform(R, np.zeros(3)))
        pose.set(new, R, angles)
        assert np.array_equal(plant.GetPositions(new, nao), plant.GetPositions(old, nao))
        for sole in frames.soles:
            assert np.array_equal(sole.CalcPoseInWorld(new).GetAsMatrix4(),
                                  sole.CalcPoseInWorld(old).GetAsMatrix4())
        assert np.array_equal(plant.CalcCenterOfMassPositionInWorld(new, [nao]),
                              plant.CalcCenterOfMassPositionInWorld(old, [nao]))
