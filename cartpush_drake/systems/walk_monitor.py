"""WalkMonitor: ground truth of a multibody walk for evaluation, and the fall test."""

from __future__ import annotations

import math

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import EventStatus, LeafSystem

from cartpush_drake.robots import nao as nao_model


def torso_tilt(R: np.ndarray) -> float:
    """Angle between the torso z axis and world z [rad]."""
    return math.acos(min(1.0, max(-1.0, float(R[2, 2]))))


class WalkMonitor(LeafSystem):
    """What the evaluation needs from the plant's true state, and the fall test.

    Never wired into control or estimation: its outputs are logged, and its
    periodic check ends the simulation (``EventStatus.ReachedTermination``)
    when the robot falls: the torso origin lower than ``fall_height`` above
    the floor or tilted more than ``fall_tilt_deg``.

    .. pydrake_system::

        name: WalkMonitor
        input_ports:
        - body_poses
        - nao_state
        output_ports:
        - torso
        - feet
        - com_true
        - cart_x

    Ports (world frame):
        body_poses: ``plant.get_body_poses_output_port()``.
        nao_state: ``plant.get_state_output_port(nao)``.
        torso: [x, y, z, tilt] of the torso origin [m, m, m, deg].
        feet: the sole frames' origins [p_L; p_R] (6) [m].
        com_true: the NAO's whole-body CoM (3) [m] (ground truth).
        cart_x: the cart chassis origin's x [m] (0 without a cart).

    Args:
        plant: the finalized plant.
        nao: the NAO's model instance.
        chassis_body_index: the cart chassis body (None: no cart).
        fall_height: [m]; fall_tilt_deg: [deg].
        period: how often the fall is checked [s] (the control period).
    """

    def __init__(self, plant: MultibodyPlant, nao: ModelInstanceIndex, *,
                 chassis_body_index=None, fall_height: float, fall_tilt_deg: float,
                 period: float):
        super().__init__()
        self._plant = plant
        self._nao = nao
        # scratch context for the CoM (a cache of the input, not state)
        self._scratch = plant.CreateDefaultContext()
        self._torso = int(plant.GetBodyByName(nao_model.TORSO_BODY, nao).index())
        self._soles = [
            (int(f.body().index()), f.GetFixedPoseInBodyFrame())
            for f in (plant.GetFrameByName(n, nao)
                      for n in (nao_model.LEFT_SOLE, nao_model.RIGHT_SOLE))]
        self._chassis = None if chassis_body_index is None else int(chassis_body_index)
        self._fall_height = fall_height
        self._fall_tilt = fall_tilt_deg
        self.body_poses_input = self.DeclareAbstractInputPort(
            "body_poses", plant.get_body_poses_output_port().Allocate())
        nq, nv = plant.num_positions(nao), plant.num_velocities(nao)
        self.nao_state_input = self.DeclareVectorInputPort("nao_state", nq + nv)
        self._nq = nq
        self.torso_output = self.DeclareVectorOutputPort("torso", 4, self._CalcTorso)
        self.feet_output = self.DeclareVectorOutputPort("feet", 6, self._CalcFeet)
        self.com_true_output = self.DeclareVectorOutputPort("com_true", 3, self._CalcCom)
        self.cart_x_output = self.DeclareVectorOutputPort("cart_x", 1, self._CalcCartX)
        self.DeclarePeriodicPublishEvent(period_sec=period, offset_sec=0.0,
                                         publish=self._CheckFall)

    def _torso_state(self, context) -> np.ndarray:
        X = self.body_poses_input.Eval(context)[self._torso]
        p = X.translation()
        tilt = math.degrees(torso_tilt(X.rotation().matrix()))
        return np.array([p[0], p[1], p[2], tilt])

    def _CalcTorso(self, context, output):
        output.SetFromVector(self._torso_state(context))

    def _CalcFeet(self, context, output):
        poses = self.body_poses_input.Eval(context)
        output.SetFromVector(np.concatenate(
            [(poses[b] @ X_BF).translation() for b, X_BF in self._soles]))

    def _CalcCom(self, context, output):
        x = self.nao_state_input.Eval(context)
        self._plant.SetPositions(self._scratch, self._nao, x[:self._nq])
        output.SetFromVector(
            self._plant.CalcCenterOfMassPositionInWorld(self._scratch, [self._nao]))

    def _CalcCartX(self, context, output):
        if self._chassis is None:
            output.SetFromVector([0.0])
            return
        output.SetFromVector([self.body_poses_input.Eval(context)[self._chassis]
                              .translation()[0]])

    def fell(self, context) -> bool:
        """Whether the robot has fallen in ``context``."""
        _, _, z, tilt = self._torso_state(context)
        return bool(z < self._fall_height or tilt > self._fall_tilt)

    def _CheckFall(self, context):
        if context.get_time() > 0 and self.fell(context):
            return EventStatus.ReachedTermination(self, "the robot fell")
        return EventStatus.Succeeded()
