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
  weight and inertia (3 × 5 g: the hands hold the handle up with +0.147 N, and the
  prismatic-z joint passes no vertical force at all).

Measured (tests/test_cart_coupling.py, NAO standing and holding the cart, a +2 N
push on the chassis, mean of 1.5–2 s): the hands' x forces on the cart are −0.9986
and −0.9983 N, sum −1.997 N (−0.15 %: the cart still creeps 4 µm/s while the arm PD
settles, so a little rolling resistance acts); the cart-side reading is the same
−1.997 N. The hands' vertical force is +0.147 N = the handle chain's weight. The two
hands also squeeze the rigid handle laterally (±0.17–0.20 N, equal and opposite):
an internal force of the closed loop, which cancels in the sum.

Both functions use the sampled reaction port (with the default
``use_sampled_output_ports=True`` it reports the last step and is zero before
the first one). Keep them off the 1 kHz plant rate: they are meant for logging at
the control rate.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context

from cartpush_drake import nao as nao_model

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
