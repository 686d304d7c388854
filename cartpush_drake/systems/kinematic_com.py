"""KinematicCom: the CoM, hand height and CoM acceleration a NAO can measure.

A NAO does not measure its floating base. What it has are the joint encoders,
the torso IMU (orientation, accelerometer) and the 8 FSRs. From these alone,
every ``period`` (10 ms, zero-order hold) the system computes, on a private
kinematic context of the plant (a scratch context, not state):

* the body in the IMU's level frame: torso origin at 0, torso orientation
  ``R_WT`` from the IMU, joints from the encoders; the CoM ``c``, the soles and
  the hands follow by forward kinematics;
* the measured ZMP in that frame, ``p = Σ_k F_k p_k / Σ_k F_k`` from the FSR
  readings F_k at their positions on the soles (``nao.FSR_POSITIONS``);
* ``com_measured = zmp_measured + (c − p)_xy`` with z the CoM height above the
  loaded soles (the soles' heights weighted by their FSR sums), so that
  ``c − p`` and ``c_z`` are purely measured while the absolute position shares
  the frame of the FSR ZMP input (in the multibody diagram
  :class:`~cartpush_drake.systems.fsr_zmp.FsrZmp`'s: the world of the robot's
  belief, anchored at the support foot's planned position);
* ``hand_height``: the mean height of the two hand points above the loaded
  soles [m] (the lever arm of the push);
* ``hand_position``: the two hand points' midpoint (x, y), placed like the
  CoM: ``zmp_measured + (h − p)_xy`` [m] (where the robot holds the handle,
  so where its cart is, from its own sensors);
* ``handle_yaw``: the heading of the handle the hands hold (the line from
  the right hand point to the left, turned by −90°) less the mean heading of
  the two soles [rad]: the cart's yaw relative to the feet, from the encoders
  alone (the IMU's yaw cancels; 0 with the handle square to the feet);
* ``com_acc_measured``: the torso acceleration in world from the accelerometer,
  ``a = R_WT f + g_W`` [m/s²] (f the specific force in T, g_W the gravity the
  robot knows: ``(0, 0, −g)``, or on a planned uniform slope θ, where the world
  frame is the slope's frame, ``g (−sin θ, 0, −cos θ)``), as the CoM
  acceleration of the cart-table model (the kinematic acceleration, gravity
  removed).

If the FSR sum is below ``min_load`` (no foot loaded) the outputs are held.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import LeafSystem

from cartpush_drake.dynamics import GRAVITY
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.frames import LevelPose, nao_frames


class KinematicCom(LeafSystem):
    """Measured CoM, lever arm and CoM acceleration from encoders, IMU and FSRs.

    .. pydrake_system::

        name: KinematicCom
        input_ports:
        - joint_positions
        - imu_orientation
        - imu_linear_acceleration
        - fsr_forces
        - zmp_measured
        output_ports:
        - com_measured
        - com_minus_zmp
        - hand_height
        - com_acc_measured
        - hand_position
        - handle_yaw

    Ports:
        joint_positions: the 26 encoder angles in ``nao.JOINT_NAMES`` order [rad].
        imu_orientation: torso orientation quaternion (w, x, y, z) from the IMU.
        imu_linear_acceleration: accelerometer specific force in the torso
            frame [m/s²] (reads (0, 0, +g) at rest).
        fsr_forces: the 8 FSR readings in ``nao.FSR_NAMES`` order [N].
        zmp_measured: the FSR ZMP (x, y) [m] (FsrZmp's ``zmp``: the world of
            the robot's belief).
        com_measured: (x, y, z) [m]: x, y = zmp_measured + (c − p); z = the
            CoM height above the loaded soles.
        com_minus_zmp: (c − p)_xy in the level frame [m].
        hand_height: mean hand-point height above the loaded soles [m].
        hand_position: (x, y) [m] of the hand points' midpoint,
            zmp_measured + (h − p) (the world of the robot's belief).
        handle_yaw: the handle's heading less the soles' mean heading [rad]
            (counter-clockwise; see above).
        com_acc_measured: torso acceleration in world (x, y, z) [m/s²].

    Args:
        plant: the finalized plant holding the NAO (kinematics only).
        nao: the NAO model instance.
        period: update period [s].
        min_load: smallest FSR sum for which the outputs are updated [N].
        gravity: the gravity vector g_W the acceleration is corrected with,
            world frame [m/s²] (default ``(0, 0, −GRAVITY)``; the multibody
            diagram passes ``FloorConfig.gravity_vector()``, the planned slope's).
    """

    def __init__(self, plant: MultibodyPlant, nao: ModelInstanceIndex,
                 period: float = 0.01, min_load: float = 5.0, gravity=None):
        super().__init__()
        self._plant = plant
        self._nao = nao
        self._kin = plant.CreateDefaultContext()
        self._min_load = float(min_load)
        self._g_W = (np.array([0.0, 0.0, -GRAVITY]) if gravity is None
                     else np.asarray(gravity, dtype=float).reshape(3))
        frames = nao_frames(plant, nao)
        self._torso, self._joints = frames.torso, frames.joints
        self._soles, self._hands = frames.soles, frames.hands
        self._pose = LevelPose(plant, nao, frames)
        self._fsr_xy = np.array([nao_model.FSR_POSITIONS[n]
                                 for n in nao_model.FSR_NAMES])
        # per sole, its 4 sites as the columns of a (3, 4) matrix, in the sole
        self._sites_foot = [np.array([[x, y, 0.0] for x, y in self._fsr_xy[k:k + 4]]).T
                            for k in (0, 4)]
        n_j = len(self._joints)
        self.joint_positions_input = self.DeclareVectorInputPort(
            "joint_positions", n_j)
        self.imu_orientation_input = self.DeclareVectorInputPort("imu_orientation", 4)
        self.imu_linear_acceleration_input = self.DeclareVectorInputPort(
            "imu_linear_acceleration", 3)
        self.fsr_forces_input = self.DeclareVectorInputPort(
            "fsr_forces", len(nao_model.FSR_NAMES))
        self.zmp_measured_input = self.DeclareVectorInputPort("zmp_measured", 2)
        self._com_index = self.DeclareDiscreteState(3)
        self._diff_index = self.DeclareDiscreteState(2)
        self._hand_index = self.DeclareDiscreteState(1)
        self._acc_index = self.DeclareDiscreteState(3)
        self._hand_xy_index = self.DeclareDiscreteState(2)
        self._handle_yaw_index = self.DeclareDiscreteState(1)
        self.com_measured_output = self.DeclareStateOutputPort(
            "com_measured", self._com_index)
        self.com_minus_zmp_output = self.DeclareStateOutputPort(
            "com_minus_zmp", self._diff_index)
        self.hand_height_output = self.DeclareStateOutputPort(
            "hand_height", self._hand_index)
        self.com_acc_measured_output = self.DeclareStateOutputPort(
            "com_acc_measured", self._acc_index)
        self.hand_position_output = self.DeclareStateOutputPort(
            "hand_position", self._hand_xy_index)
        self.handle_yaw_output = self.DeclareStateOutputPort(
            "handle_yaw", self._handle_yaw_index)
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=period, offset_sec=0.0, update=self._Update)

    @staticmethod
    def encoder_selector(plant: MultibodyPlant, nao: ModelInstanceIndex) -> np.ndarray:
        """Matrix S with ``S [q_nao; v_nao]`` = the 26 encoder angles.

        For a ``MatrixGain`` between ``plant.get_state_output_port(nao)`` and
        ``joint_positions`` (the floating base is not selected).
        """
        q0 = min(plant.get_joint(j).position_start()
                 for j in plant.GetJointIndices(nao)
                 if plant.get_joint(j).num_positions() > 0)
        n = plant.num_positions(nao) + plant.num_velocities(nao)
        S = np.zeros((len(nao_model.JOINT_NAMES), n))
        for k, name in enumerate(nao_model.JOINT_NAMES):
            S[k, plant.GetJointByName(name, nao).position_start() - q0] = 1.0
        return S

    def measure(self, joint_positions, quaternion_wxyz, fsr_forces):
        """The level-frame kinematics: ``(c, p_xy, z_support, hand_height)``.

        c is the CoM relative to the torso origin in the level frame [m], p the
        FSR ZMP in that frame [m], z_support the loaded soles' height [m].
        Returns None when the FSR sum is below ``min_load``.
        """
        f = np.asarray(fsr_forces, dtype=float)
        if float(f.sum()) < self._min_load:
            return None
        c, px, py, z_s, z_h, _ = self._measure(joint_positions,
                                                _level_rotation(quaternion_wxyz), f)
        return c, np.array([px, py]), z_s, z_h

    def _measure(self, joint_positions, R_WT: RotationMatrix, f: np.ndarray):
        """:meth:`measure` with the IMU rotation given and a load, p as floats:
        ``(c, p_x, p_y, z_support, hand_height, hands)``, ``hands`` the hand
        points' midpoint in the level frame [m]."""
        total = float(f.sum())
        plant, ctx = self._plant, self._kin
        self._pose.set(ctx, R_WT, joint_positions)
        c = plant.CalcCenterOfMassPositionInWorld(ctx, [self._nao])
        X_L = self._soles[0].CalcPoseInWorld(ctx)
        X_R = self._soles[1].CalcPoseInWorld(ctx)
        # Σ F_k (X p_k), sensor by sensor (the sites' columns: X @ p_k each)
        px = py = 0.0
        fk = f.tolist()
        for k0, X, sites in ((0, X_L, self._sites_foot[0]), (4, X_R, self._sites_foot[1])):
            cols = X.multiply(sites).tolist()
            for j in range(4):
                px += fk[k0 + j] * cols[0][j]
                py += fk[k0 + j] * cols[1][j]
        f_l = float(f[:4].sum())
        w = min(max(f_l / total, 0.0), 1.0)
        z_s = w * X_L.translation()[2] + (1.0 - w) * X_R.translation()[2]
        h_l, h_r = (f.CalcPoseInWorld(ctx).translation() for f in self._hands)
        h = 0.5 * (h_l + h_r)
        self._handle_yaw = _handle_yaw(h_l, h_r, X_L, X_R)
        return c, px / total, py / total, z_s, float(h[2]) - z_s, h

    def _Update(self, context, discrete_state):
        q = self.imu_orientation_input.Eval(context)
        f = self.fsr_forces_input.Eval(context)
        loaded = float(f.sum()) >= self._min_load
        if loaded or np.linalg.norm(q) > 0.5:
            R = _level_rotation(q)
        if np.linalg.norm(q) > 0.5:
            a = R.matrix() @ self.imu_linear_acceleration_input.Eval(context)
            a = a + self._g_W
            discrete_state.set_value(self._acc_index, a)
        if not loaded:
            return
        c, px, py, z_s, z_h, h = self._measure(self.joint_positions_input.Eval(context), R, f)
        zmp = self.zmp_measured_input.Eval(context)
        d = [c[0] - px, c[1] - py]
        discrete_state.set_value(self._com_index,
                                 [zmp[0] + d[0], zmp[1] + d[1], c[2] - z_s])
        discrete_state.set_value(self._diff_index, d)
        discrete_state.set_value(self._hand_index, [z_h])
        discrete_state.set_value(self._hand_xy_index,
                                 [zmp[0] + h[0] - px, zmp[1] + h[1] - py])
        discrete_state.set_value(self._handle_yaw_index, [self._handle_yaw])


def _handle_yaw(h_l, h_r, X_L, X_R) -> float:
    """The heading of the line from hand point ``h_r`` to ``h_l``, turned by
    −90°, less the mean heading of the soles ``X_L``, ``X_R`` (one frame) [rad]."""
    handle = math.atan2(-(h_l[0] - h_r[0]), h_l[1] - h_r[1])
    yaw_l, yaw_r = (math.atan2(R[1, 0], R[0, 0])
                    for R in (X_L.rotation().matrix(), X_R.rotation().matrix()))
    feet = yaw_l + 0.5 * _wrap(yaw_r - yaw_l)
    return _wrap(handle - feet)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _level_rotation(quaternion_wxyz) -> RotationMatrix:
    """``R_WT`` of the IMU's quaternion (w, x, y, z), normalised."""
    q = np.asarray(quaternion_wxyz, dtype=float)
    return RotationMatrix(Quaternion(q / np.linalg.norm(q)))
