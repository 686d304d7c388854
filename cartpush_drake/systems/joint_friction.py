"""JointFriction: the Coulomb (dry) friction of the NAO's gearboxes, at the control rate.

Drake's joints have viscous damping (``joint.set_default_damping``, handled
implicitly by SAP) but no dry friction, so this system computes, every
``period`` (10 ms), the tanh-regularised Coulomb torque of each actuated joint
from the NAO's joint velocities and holds it until the next tick::

    τ_k = −F_c · tanh(ω_k / ω_ε)

Two outputs carry the same torque:

* ``actuation`` (NAO actuator order) for ``plant.get_actuation_input_port(nao)``.
  For PD-controlled actuators Drake adds it to the PD torque as a feed-forward
  term *inside* the effort clamp, ``u = clamp(−Kp(q − q_d) − Kd(v − v_d) + τ,
  ±e)`` (checked: a constant 0.5 N·m moves a kp = 100 joint by 5 mrad; with
  the PD saturated the net actuation is the limit e, so friction is not felt
  while the servo saturates);
* ``generalized_force`` (full plant, nv) for the applied generalized-force
  input, outside the clamp (the physical place of friction, but that port is
  shared: sum it with the cart's rolling resistance there).

Chatter: the torque is sampled, so its slope ``F_c/ω_ε`` acts as a delayed
damping. A position-controlled joint absorbs a torque step ``Δτ`` as a
velocity of at most ``Δτ/K_d``, so the loop ``ω_k → τ_k → ω_{k+1}`` is a
contraction when ``F_c/(ω_ε K_d) < 1``: ω_ε = 0.2 rad/s with F_c = 0.1 N·m
and K_d = 2 N·m·s/rad gives 0.25. The price of the regularisation: at rest
(``|ω| ≪ ω_ε``) there is no stiction.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import LeafSystem


class JointFriction(LeafSystem):
    """Sampled tanh-regularised Coulomb friction of a model instance's actuated joints.

    .. pydrake_system::

        name: JointFriction
        input_ports:
        - nao_state
        output_ports:
        - actuation
        - generalized_force

    Ports:
        nao_state: ``plant.get_state_output_port(nao)`` [q; v] of the instance.
        actuation: the friction torques τ [N·m] (``plant.num_actuators(nao)``
            values, JointActuatorIndex order).
        generalized_force: the same torques at the joints' velocity indices of
            the whole plant (``plant.num_velocities()`` values, zeros elsewhere)
            [N·m].

    Args:
        plant: the finalized plant.
        nao: the model instance.
        coulomb: Coulomb friction torque F_c per actuator [N·m] (>= 0); see
            :func:`cartpush_drake.robots.servos.coulomb_friction`.
        omega_eps: tanh regularisation velocity ω_ε [rad/s] (> 0).
        period: sample period [s] (the 10 ms control period).
    """

    def __init__(self, plant: MultibodyPlant, nao: ModelInstanceIndex, coulomb,
                 omega_eps: float = 0.2, period: float = 0.01):
        super().__init__()
        actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices(nao)]
        fc = np.asarray(coulomb, dtype=float).reshape(-1)
        if fc.size != len(actuators):
            raise ValueError(f"JointFriction needs {len(actuators)} Coulomb torques")
        if np.any(fc < 0.0) or omega_eps <= 0.0 or period <= 0.0:
            raise ValueError("JointFriction: coulomb >= 0, omega_eps > 0 and period > 0")
        self._fc = fc
        self._omega_eps = float(omega_eps)
        self._period = float(period)
        nv = plant.num_velocities()
        v_inst = plant.GetVelocitiesFromArray(nao, np.arange(nv, dtype=float)).astype(int)
        starts = [a.joint().velocity_start() for a in actuators]
        #: index of each actuated joint's velocity in the instance state [q; v]
        self._v_index = plant.num_positions(nao) + np.array(
            [int(np.flatnonzero(v_inst == s)[0]) for s in starts], dtype=int)
        self._full_index = np.array(starts, dtype=int)
        self._nv = nv
        n = len(actuators)
        self._state_index = self.DeclareDiscreteState(n)
        self.nao_state_input = self.DeclareVectorInputPort(
            "nao_state", plant.num_positions(nao) + plant.num_velocities(nao))
        self.actuation_output = self.DeclareStateOutputPort("actuation", self._state_index)
        self.generalized_force_output = self.DeclareVectorOutputPort(
            "generalized_force", nv, self._CalcGeneralized,
            {self.discrete_state_ticket(self._state_index)})
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=self._period, offset_sec=0.0, update=self._Update)

    @property
    def coulomb(self) -> np.ndarray:
        """F_c per actuator [N·m]."""
        return self._fc.copy()

    def torque(self, omega) -> np.ndarray:
        """Friction torques [N·m] at the actuated joints' velocities ``omega`` [rad/s]."""
        return -self._fc * np.tanh(np.asarray(omega, dtype=float) / self._omega_eps)

    def joint_velocities(self, context) -> np.ndarray:
        """The actuated joints' velocities read from the input [rad/s]."""
        return self.nao_state_input.Eval(context)[self._v_index]

    def _CalcGeneralized(self, context, output):
        tau = np.zeros(self._nv)
        tau[self._full_index] = context.get_discrete_state(self._state_index).get_value()
        output.SetFromVector(tau)

    def _Update(self, context, discrete_state):
        discrete_state.set_value(self._state_index,
                                 self.torque(self.joint_velocities(context)))
