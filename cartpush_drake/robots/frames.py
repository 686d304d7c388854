"""The NAO's bodies, joints and frames that the robot-side systems look up."""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from cartpush_drake.robots import nao as nao_model


@dc.dataclass(frozen=True)
class NaoFrames:
    """The torso body, the joints (``nao.JOINT_NAMES`` order), the sole frames
    (left, right) and the hand frames (left, right) of one NAO instance."""

    torso: object
    joints: list
    soles: list
    hands: list


def nao_frames(plant: MultibodyPlant, nao: ModelInstanceIndex) -> NaoFrames:
    """Looks up :class:`NaoFrames` of the instance ``nao`` in ``plant``."""
    return NaoFrames(
        torso=plant.GetBodyByName(nao_model.TORSO_BODY, nao),
        joints=[plant.GetJointByName(n, nao) for n in nao_model.JOINT_NAMES],
        soles=[plant.GetFrameByName(n, nao) for n in (nao_model.LEFT_SOLE, nao_model.RIGHT_SOLE)],
        hands=[plant.GetFrameByName(n, nao) for n in (nao_model.LEFT_HAND, nao_model.RIGHT_HAND)])


class LevelPose:
    """Poses the NAO on a scratch plant context in one ``SetPositions``: the
    torso origin at the world origin with the orientation ``R_WT`` and the
    joints at the encoder angles (``nao.JOINT_NAMES`` order) [rad].

    The same positions as ``joint.set_angle`` per joint followed by
    ``plant.SetFreeBodyPose(ctx, torso, RigidTransform(R_WT, 0))``, bit for
    bit (the free body's quaternion is ``R_WT.ToQuaternion()``, as
    ``SetFreeBodyPose`` stores it), with one cache invalidation instead of 27.

    Args:
        plant: the finalized plant.
        nao: the NAO model instance.
        frames: its :class:`NaoFrames`.
    """

    def __init__(self, plant: MultibodyPlant, nao: ModelInstanceIndex, frames: NaoFrames):
        self._plant, self._nao = plant, nao
        # where each plant position sits in the instance's position vector
        order = plant.GetPositionsFromArray(nao, np.arange(plant.num_positions(), dtype=float))
        where = {int(g): k for k, g in enumerate(order)}
        start = frames.torso.floating_positions_start()
        self._quat = np.array([where[start + i] for i in range(4)])   # (w, x, y, z)
        self._pos = np.array([where[start + 4 + i] for i in range(3)])
        self._joint = np.array([where[j.position_start()] for j in frames.joints])
        if len(set(self._quat) | set(self._pos) | set(self._joint)) != len(order):
            raise ValueError("LevelPose: the NAO's positions are not its floating torso "
                             "and the encoder joints")
        self._q = np.zeros(len(order))

    def set(self, context, R_WT: RotationMatrix, joint_positions) -> None:
        """Writes the pose into the plant ``context`` (a scratch context)."""
        q = self._q
        q[self._joint] = joint_positions
        q[self._quat] = R_WT.ToQuaternion().wxyz()
        q[self._pos] = 0.0
        self._plant.SetPositions(context, self._nao, q)
