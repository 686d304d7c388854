"""Ground-truth hand–cart interaction force, read back from the plant (evaluation only).

The hands hold the handle through ball constraints (``cart.attach_hands``). Drake
1.51 folds constraint forces into the joint reaction forces
(``MultibodyPlant.get_reaction_forces_output_port()``; drake#18749), so there are two
places where the push shows up:

* **Robot side, per hand** (:func:`hand_forces_on_cart_W`): NAO's effector bodies
  ``l_gripper`` / ``r_gripper`` are massless and welded to the wrists by the fixed
  joints ``l_gripper_fixedjoint`` / ``r_gripper_fixedjoint``; the ball constraint acts
  on the gripper. The gripper is massless, so the wrist's force on it balances the
  constraint force, and the reaction reported at the weld, ``F_CJc_Jc`` (on the child
  = gripper, at Jc, expressed in Jc), *is* the force the hand exerts on the handle.
  It is rotated to the world with ``R_WJc``.
* **Cart side, total** (:func:`handle_force_on_chassis_W`): the reaction at the
  first handle joint (chassis → prismatic z ``handle_z_joint``) is the force the
  chassis exerts on the handle chain; its negative is the force that reaches the
  chassis through the handle. It differs from the hands' sum by the handle chain's
  weight and inertia (3 × 5 g: the hands hold the handle up with +0.147 N, and
  without a handle spring the prismatic-z joint passes no vertical force at all;
  with one, ``CartRealismConfig.handle_vertical_stiffness``, the reaction there
  includes the spring and its damper).

:class:`HandForceSensor` does the same inside a diagram (outputs computed when a
logger reads them), for logging the ground truth next to the estimators.

The functions and the system use the sampled reaction port (with the default
``use_sampled_output_ports=True`` it reports the last step and is zero before
the first one). Keep them off the 1 kHz plant rate: they are meant for logging at
the control rate.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context, LeafSystem, ValueProducer

from cartpush_drake.robots import nao as nao_model

#: NAO's hand weld joints, left then right.
HAND_WELD_JOINTS = (nao_model.LEFT_HAND_WELD_JOINT, nao_model.RIGHT_HAND_WELD_JOINT)


def _reaction_force_W(plant: MultibodyPlant, plant_context: Context, joint,
                      reactions) -> np.ndarray:
    """Reaction force on the joint's child at Jc, expressed in W [N]."""
    f_Jc = reactions[int(joint.index())].translational()
    R_WJc = joint.frame_on_child().CalcPoseInWorld(plant_context).rotation()
    return R_WJc @ f_Jc


def hand_forces_on_cart_W(plant: MultibodyPlant, plant_context: Context,
                          nao_instance, joint_names=HAND_WELD_JOINTS) -> np.ndarray:
    """Force each hand exerts on the handle, in world (rows: left, right) [N].

    Args:
        plant: The finalized plant.
        plant_context: The plant's context.
        nao_instance: NAO's model instance.
        joint_names: The fixed joints from each wrist to its massless gripper
            body that carries the ball constraint.
    """
    reactions = plant.get_reaction_forces_output_port().Eval(plant_context)
    return np.array([
        _reaction_force_W(plant, plant_context,
                          plant.GetJointByName(name, nao_instance), reactions)
        for name in joint_names])


def handle_force_on_chassis_W(plant: MultibodyPlant, plant_context: Context,
                              cart) -> np.ndarray:
    """Force the handle chain exerts on the chassis, in world [N].

    It is minus the reaction at the first handle joint (chassis → ``handle_z``).
    With the hands holding the handle this equals the sum of the hands' forces on
    the cart minus the handle chain's weight and inertial force.
    """
    reactions = plant.get_reaction_forces_output_port().Eval(plant_context)
    return -_reaction_force_W(plant, plant_context, cart.handle_joints[0], reactions)


class HandForceSensor(LeafSystem):
    """Ground-truth hand forces on the cart (evaluation only).

    .. pydrake_system::

        name: HandForceSensor
        input_ports:
        - reaction_forces
        - plant_state
        output_ports:
        - F_Hands_W
        - F_Handle_W

    Ports:
        reaction_forces: ``plant.get_reaction_forces_output_port()``.
        plant_state: ``plant.get_state_output_port()`` (the whole plant's
            state; its positions pose the three weld frames on a private
            kinematic context of the plant).
        F_Hands_W: [left xyz, right xyz], the force each hand exerts on the
            handle, world frame [N] (as :func:`hand_forces_on_cart_W`).
        F_Handle_W: the force reaching the chassis through the handle, world
            frame [N] (as :func:`handle_force_on_chassis_W`).

    Both outputs are computed from the inputs when evaluated (direct
    feedthrough, no state): a logger at the control period reads them at its
    sample times, and nothing evaluates them at the plant rate. Only the
    three joint frames' orientations are computed (not the list of every
    body's pose, which costs a Python object per body at each read).
    """

    def __init__(self, plant: MultibodyPlant, nao_instance, cart, *,
                 joint_names=HAND_WELD_JOINTS):
        super().__init__()
        joints = [plant.GetJointByName(n, nao_instance) for n in joint_names]
        joints.append(cart.handle_joints[0])
        self._plant = plant
        self._kin = plant.CreateDefaultContext()  # scratch: kinematics only
        self._nq = plant.num_positions()
        # (joint index, frame Jc, sign) per reading.
        self._readings = [(int(j.index()), j.frame_on_child(),
                           -1.0 if k == len(joints) - 1 else 1.0)
                          for k, j in enumerate(joints)]
        self._n_hands = len(joint_names)
        self._reaction_port = self.DeclareAbstractInputPort(
            "reaction_forces", plant.get_reaction_forces_output_port().Allocate())
        self._state_port = self.DeclareVectorInputPort(
            "plant_state", plant.num_multibody_states())
        inputs = {self._reaction_port.ticket(), self._state_port.ticket()}
        # one read of the inputs per evaluation time, shared by both outputs
        self._forces = self.DeclareCacheEntry(
            description="forces", prerequisites_of_calc=inputs,
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(np.zeros(3 * len(self._readings))),
                calc=self._CalcForces))
        self.F_Hands_W_port = self.DeclareVectorOutputPort(
            "F_Hands_W", 3 * self._n_hands,
            lambda context, out: out.SetFromVector(self._forces.Eval(context)[:-3]),
            prerequisites_of_calc=inputs)
        self.F_Handle_W_port = self.DeclareVectorOutputPort(
            "F_Handle_W", 3,
            lambda context, out: out.SetFromVector(self._forces.Eval(context)[-3:]),
            prerequisites_of_calc=inputs)

    def _CalcForces(self, context, value):
        """[hands…, handle] forces in world, stacked (3 per reading) [N]."""
        reactions = self._reaction_port.Eval(context)
        plant, kin = self._plant, self._kin
        plant.SetPositions(kin, self._state_port.Eval(context)[:self._nq])
        forces = []
        for joint_index, frame_Jc, sign in self._readings:
            R_WJc = frame_Jc.CalcRotationMatrixInWorld(kin)
            forces.append(sign * (R_WJc @ reactions[joint_index].translational()))
        value.set_value(np.concatenate(forces))
