"""RollingGate: does the cart roll? A per-tick sample weight from leg odometry.

A cart at rest has no rolling drag, so eq. (3) of Hawley & Suleiman holds only
while the cart rolls: a push sample taken while the cart stands (stop-and-go
walking, e.g. with gearbox play) reads a lighter load. The hands hold the
cart's handle rigidly, so the cart moves with the hands; the gate estimates
the hands' forward speed over the floor from what a NAO measures and turns it
into a weight in [0, 1] for the mass estimators' ``sample_weight`` input.

Every ``period`` (10 ms, from the previous tick's readings, zero-order hold):

* **Leg odometry in the stance sole's frame.** On a private kinematic context
  of the robot model the joints are set to the encoder angles (the torso's pose
  is irrelevant); the hands' mean point is expressed in each sole frame,
  ``h_s = X_{W,s}^{-1} p_{W,hand}`` (s = left, right). The stance sole is flat
  on the floor and does not slip, so within one stance the hands' forward
  position over the floor is ``x = anchor + h_stance,x`` [m]. No IMU
  orientation enters (its noise and bias would add to the leg chain's).
* **Stance switch.** The stance sole is the one whose FSR sum (``foot_forces``)
  is larger. At a switch the anchor is re-set so that x continues with the old
  sole's increment over that tick: ``anchor = x_prev + (h_old − h_old,prev) −
  h_new`` (leg odometry that hands over from foot to foot).
* **Speed.** ``v`` [m/s] is the least-squares slope of x over the last
  ``window`` ticks (a causal differentiator that averages the encoders'
  quantization, lag ``(window − 1)/2`` ticks).
* **Weight.** ``w = clip((v − v_lo) / (v_hi − v_lo), 0, 1)``: 0 below
  ``v_lo`` (standing, or rolling back), 1 above ``v_hi``, linear in between.
  Until ``window`` ticks are in, ``v`` is NaN and ``w = 1``.

Frames: the sole frames of the robot model (x forward along the foot, z up);
with straight walking their x is the walking direction.

.. pydrake_system::

    name: RollingGate
    input_ports:
    - joint_positions
    - foot_forces
    output_ports:
    - rolling_weight
    - hand_speed

Ports:
    joint_positions: the 26 encoder angles in ``nao.JOINT_NAMES`` order [rad].
    foot_forces: the FSR sums (left, right) [N].
    rolling_weight: w, the weight of this tick's samples [-], in [0, 1].
    hand_speed: v, the hands' forward speed over the floor [m/s] (NaN at first).

Args:
    plant: a finalized plant holding the NAO (kinematics only).
    nao: the NAO model instance.
    period: update period [s].
    speed_low, speed_high: v_lo < v_hi of the weight ramp [m/s] (equal: a
        step from 0 to 1 at that speed).
    window: ticks of the least-squares slope (>= 2).
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import LeafSystem

from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.frames import LevelPose, nao_frames

# Layout of the odometry state: anchor [m], stance sole (0 left, 1 right),
# the previous tick's h_x per sole [m], ticks so far.
_ANCHOR, _STANCE, _H_L, _H_R, _TICKS = range(5)


class RollingGate(LeafSystem):
    """Per-tick weight "the cart rolls" from stance-sole leg odometry (see the module doc)."""

    def __init__(self, plant: MultibodyPlant, nao: ModelInstanceIndex, period: float = 0.01,
                 speed_low: float = 0.002, speed_high: float = 0.008, window: int = 5):
        super().__init__()
        if not 0.0 <= speed_low <= speed_high:
            raise ValueError("RollingGate needs 0 <= speed_low <= speed_high")
        if window < 2 or period <= 0.0:
            raise ValueError("RollingGate needs window >= 2 and period > 0")
        self._plant = plant
        self._kin = plant.CreateDefaultContext()
        frames = nao_frames(plant, nao)
        self._torso, self._joints = frames.torso, frames.joints
        self._soles, self._hands = frames.soles, frames.hands
        self._pose = LevelPose(plant, nao, frames)
        self._lo, self._hi = float(speed_low), float(speed_high)
        self._n = int(window)
        tt = np.arange(self._n) * float(period)
        tt -= tt.mean()
        self._slope = tt / float(np.dot(tt, tt))  # v = slope · (x over the window)
        self.joint_positions_input = self.DeclareVectorInputPort(
            "joint_positions", len(nao_model.JOINT_NAMES))
        self.foot_forces_input = self.DeclareVectorInputPort("foot_forces", 2)
        self._odo_index = self.DeclareDiscreteState(np.zeros(5))
        self._ring_index = self.DeclareDiscreteState(np.zeros(self._n))
        self._out_index = self.DeclareDiscreteState(np.array([1.0, np.nan]))
        self.rolling_weight_output = self.DeclareVectorOutputPort(
            "rolling_weight", 1, lambda ctx, out: out.SetFromVector([self._out(ctx)[0]]),
            prerequisites_of_calc={self.discrete_state_ticket(self._out_index)})
        self.hand_speed_output = self.DeclareVectorOutputPort(
            "hand_speed", 1, lambda ctx, out: out.SetFromVector([self._out(ctx)[1]]),
            prerequisites_of_calc={self.discrete_state_ticket(self._out_index)})
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=period, offset_sec=0.0, update=self._Update)

    def _out(self, context) -> np.ndarray:
        return context.get_discrete_state(self._out_index).get_value()

    def hands_in_soles(self, joint_positions) -> np.ndarray:
        """The hands' mean point in the (left, right) sole frames, x only [m]."""
        ctx = self._kin
        self._pose.set(ctx, RotationMatrix(), joint_positions)
        p = 0.5 * sum(h.CalcPoseInWorld(ctx).translation() for h in self._hands)
        return np.array([(s.CalcPoseInWorld(ctx).inverse() @ p)[0] for s in self._soles])

    def weight(self, speed: float) -> float:
        """The ramp ``clip((v − v_lo)/(v_hi − v_lo), 0, 1)`` (1 for a NaN speed)."""
        if np.isnan(speed):
            return 1.0
        if self._hi <= self._lo:
            return 1.0 if speed > self._lo else 0.0
        return min(max((speed - self._lo) / (self._hi - self._lo), 0.0), 1.0)

    def _Update(self, context, discrete_state):
        odo = context.get_discrete_state(self._odo_index).get_value().copy()
        ring = context.get_discrete_state(self._ring_index).get_value().copy()
        h = self.hands_in_soles(self.joint_positions_input.Eval(context))
        f = self.foot_forces_input.Eval(context)
        stance = 1 if f[1] > f[0] else 0
        old = int(odo[_STANCE])
        if odo[_TICKS] == 0:
            odo[_ANCHOR] = 0.0
        elif stance != old:  # hand over: continue with the old sole's increment
            x_prev = ring[-1]
            odo[_ANCHOR] = x_prev + (h[old] - odo[_H_L + old]) - h[stance]
        x = odo[_ANCHOR] + h[stance]
        ring[:-1] = ring[1:]
        ring[-1] = x
        odo[_STANCE], odo[_H_L], odo[_H_R] = stance, h[0], h[1]
        odo[_TICKS] += 1
        v = float(np.dot(self._slope, ring)) if odo[_TICKS] >= self._n else np.nan
        discrete_state.set_value(self._odo_index, odo)
        discrete_state.set_value(self._ring_index, ring)
        discrete_state.set_value(self._out_index, [self.weight(v), v])
