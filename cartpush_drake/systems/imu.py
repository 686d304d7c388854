"""NAO's torso inertial unit: gyrometer, accelerometer and orientation.

Reads the torso's kinematics from the plant's body-indexed output ports
(poses, spatial velocities, spatial accelerations; ``inputs="bodies"``, the
default), or the ideal readings of Drake's C++ ``Gyroscope`` and
``Accelerometer`` and the torso's floating-base quaternion from the plant's
state (``inputs="measurements"``, what :func:`add_imu` wires: no body list is
converted to Python), and produces, every ``period`` (default 10 ms,
zero-order hold):

* ``angular_velocity``: ω of the torso, expressed in the torso frame T [rad/s];
* ``linear_acceleration``: the specific force at the accelerometer point A
  (``ImuTorsoAccelerometer_frame``, (−0.008, 0.00606, 0.027) m in T [S10]),
  expressed in T [m/s²]: f = R_TW (a_WA − g_W), so a robot standing still
  reads (0, 0, +9.81); g_W is the plant's gravity vector, read once at
  construction (on an ``incline`` floor the tilted ``g (−sin θ, 0, −cos θ)``
  of the slope's frame, which ``add_floor`` sets before ``Finalize``);
* ``orientation``: torso orientation in world, unit quaternion (w, x, y, z);
* ``roll_pitch_yaw``: the same orientation as roll, pitch, yaw [rad] (the
  NAO's AngleX / AngleY / AngleZ).

With the plant's default ``use_sampled_output_ports`` the acceleration is the
one of the last completed plant step (zero before the first step).

``ImuConfig.latency_ticks`` > 0 delays every output by that many ticks (a
ring buffer in the discrete state; the initial outputs until then).

Sensor faults (``faults``, none by default; the scenario's ``sensors.faults``)
are applied after the sensor model and before the latency, from the first tick
at or after their ``start`` [s], deterministically. ``imu_gyro`` faults act on
``angular_velocity`` (each axis): ``dead`` reads 0, ``stuck`` holds ``size``
[rad/s] or the last reading before ``start``, ``drift`` adds a bias growing at
``size`` [rad/s per s], ``dropout`` holds the last reading before ``start``
for ``size`` seconds. A dropout of ``all`` holds every output (the whole
unit's frame) for ``size`` seconds. Only with faults is a state of the last
outputs declared (the default Context is unchanged).

Nothing in the estimation side integrates ``angular_velocity``: the
``orientation`` output is the IMU's own fused attitude (the NAO's
AngleX/AngleY), so a gyro fault shows in ``angular_velocity`` alone.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialAcceleration, SpatialVelocity
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.sensors import Accelerometer, Gyroscope

from cartpush_drake.estimation import FAULT_KINDS
from cartpush_drake.robots import nao as nao_model

#: Initial outputs (angular_velocity, linear_acceleration, orientation wxyz,
#: roll_pitch_yaw) and their number, one latency-ring slot.
_INITIAL_OUTPUTS = np.array([0.0] * 6 + [1.0, 0.0, 0.0, 0.0] + [0.0] * 3)
_SLOT = len(_INITIAL_OUTPUTS)
#: Values of the ``inputs`` argument of :class:`Imu`.
INPUTS = ("bodies", "measurements")


def imu_faults(faults) -> list[tuple[slice, str, float, float | None]]:
    """The IMU faults among ``faults`` (objects with ``sensor``, ``kind``,
    ``start`` [s], ``size``) as ``(output rows, kind, start, size)``: the
    ``imu_gyro`` ones (rows 0:3, the angular velocity) and a dropout of
    ``all`` (every row); other sensors' faults are skipped.

    Raises:
        ValueError: a gyro fault of an unknown kind, a negative start, a
            missing drift rate or a dropout without a duration > 0 (one line).
    """
    out = []
    for fault in faults or ():
        if fault.sensor == "imu_gyro":
            rows = slice(0, 3)
        elif fault.sensor == "all" and fault.kind == "dropout":
            rows = slice(0, _SLOT)
        else:
            continue
        kind, start, size = fault.kind, float(fault.start), fault.size
        if kind not in FAULT_KINDS:
            raise ValueError(f"IMU fault: kind must be {'|'.join(FAULT_KINDS)}, got {kind!r}")
        if not start >= 0.0:
            raise ValueError(f"IMU fault: start must be >= 0 s, got {start}")
        if kind == "drift" and (size is None or not np.isfinite(float(size))):
            raise ValueError("IMU fault: drift needs size, the rate [rad/s per s]")
        if kind == "dropout" and (size is None or not float(size) > 0.0):
            raise ValueError("IMU fault: dropout needs size > 0, its duration [s]")
        out.append((rows, kind, start, None if size is None else float(size)))
    return out


def _cross(a, b) -> np.ndarray:
    """``numpy.cross`` of two 3-vectors, without its axis handling (the same
    products and differences, in the same order)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _rng(seed: int, tick: int) -> np.random.Generator:
    """``numpy.random.default_rng((seed, tick))``: the same stream, built
    without ``default_rng``'s argument dispatch."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence((seed, tick))))


@dc.dataclass
class ImuConfig:
    """Sensor model of the IMU (defaults: ideal sensor).

    Noise is Gaussian, drawn from a generator seeded by the system's ``seed``
    and the tick number (reproducible).

    Args:
        period: Update period [s] (NAO's control period 0.01 s).
        gyro_noise_std: Std of the angular-velocity noise per axis [rad/s].
        gyro_bias: Angular-velocity bias, 3 values in T or empty [rad/s].
        accel_noise_std: Std of the specific-force noise per axis [m/s²].
        accel_bias: Specific-force bias, 3 values in T or empty [m/s²].
        orientation_noise_std: Std of a small random rotation (per roll,
            pitch, yaw axis, applied in T) of the orientation outputs [rad].
        orientation_bias: A constant attitude error of the orientation
            outputs, (roll, pitch, yaw) applied in T after the noise
            [rad], or empty (none). It models a bias of the NAO's attitude
            estimate (AngleX/AngleY); the gyro and accelerometer readings
            stay in the true torso frame.
        latency_ticks: Every output is the one computed this many ticks
            (``period``) earlier [-] (0 = none); until the first delayed value
            the outputs keep their initial values (zeros, identity
            quaternion).
    """

    period: float = 0.01  # [s]
    gyro_noise_std: float = 0.0  # [rad/s]
    gyro_bias: list[float] = dc.field(default_factory=list)  # [rad/s]
    accel_noise_std: float = 0.0  # [m/s^2]
    accel_bias: list[float] = dc.field(default_factory=list)  # [m/s^2]
    orientation_noise_std: float = 0.0  # [rad]
    orientation_bias: list[float] = dc.field(default_factory=list)  # [rad]
    latency_ticks: int = 0  # [ticks of period]


class Imu(LeafSystem):
    """Torso IMU of the NAO (gyro, accelerometer, orientation).

    .. pydrake_system::

        name: Imu
        input_ports:
        - body_poses
        - body_spatial_velocities
        - body_spatial_accelerations
        output_ports:
        - angular_velocity
        - linear_acceleration
        - orientation
        - roll_pitch_yaw

    Connect the inputs to ``plant.get_body_poses_output_port()``,
    ``plant.get_body_spatial_velocities_output_port()`` and
    ``plant.get_body_spatial_accelerations_output_port()``.

    With ``inputs="measurements"`` the inputs are instead (see
    :func:`add_imu`, which adds and connects them):

    Ports:
        gyro_measurement: ω of the torso in T [rad/s] (a Drake ``Gyroscope``
            on the torso, X_BS the identity).
        accel_measurement: the specific force R_TW (a_WA − g_W) at A, in T
            [m/s²] (a Drake ``Accelerometer`` on the torso at p_TA, without
            rotation, with the plant's gravity).
        plant_state: the plant's full state [q; v]; the torso's floating-base
            quaternion (w, x, y, z) is read from q.
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        instance: ModelInstanceIndex,
        config: ImuConfig | None = None,
        *,
        seed: int = 0,
        faults=(),
        inputs: str = "bodies",
    ):
        """Resolves the torso body and the accelerometer offset once.

        Args:
            plant: the finalized plant holding the NAO.
            instance: the NAO model instance.
            config: sensor model; default ideal sensor every 0.01 s.
            seed: seed of the noise generator.
            faults: sensor faults (the scenario's ``sensors.faults``); the
                ``imu_gyro`` ones and a dropout of ``all`` apply (module doc).
            inputs: ``"bodies"`` (the plant's body-list ports) or
                ``"measurements"`` (the C++ sensors' vectors and the plant
                state, see the class docstring).
        """
        super().__init__()
        self._config = config = config or ImuConfig()
        for field in ("gyro_bias", "accel_bias", "orientation_bias"):
            if len(getattr(config, field)) not in (0, 3):
                raise ValueError(f"ImuConfig.{field} needs 0 or 3 values")
        lat = config.latency_ticks
        if isinstance(lat, bool) or not isinstance(lat, (int, np.integer)) or lat < 0:
            raise ValueError(f"ImuConfig.latency_ticks must be a whole number >= 0, "
                             f"got {lat!r}")
        self._latency = int(lat)
        self._gyro_bias = np.array(config.gyro_bias or (0.0, 0.0, 0.0), float)
        self._accel_bias = np.array(config.accel_bias or (0.0, 0.0, 0.0), float)
        self._R_bias = (RotationMatrix(RollPitchYaw(np.asarray(config.orientation_bias, float)))
                        if config.orientation_bias else None)
        self._seed = int(seed)
        torso = plant.GetBodyByName(nao_model.TORSO_BODY, instance)
        self._torso_index = int(torso.index())
        scratch = plant.CreateDefaultContext()
        accel_frame = plant.GetFrameByName(nao_model.IMU_ACCELEROMETER_FRAME,
                                           instance)
        #: Accelerometer position in the torso frame [m].
        self.p_TA = accel_frame.CalcPose(scratch, torso.body_frame()).translation()
        self._g_W = np.asarray(plant.gravity_field().gravity_vector(), float)

        if inputs not in INPUTS:
            raise ValueError(f"Imu: inputs must be {'|'.join(INPUTS)}, got {inputs!r}")
        self._measured = inputs == "measurements"
        if self._measured:
            if not (torso.is_floating_base_body() and torso.has_quaternion_dofs()):
                raise ValueError("Imu(inputs='measurements') needs the torso as a "
                                 "quaternion floating base")
            #: The torso quaternion (w, x, y, z) in the plant's state vector.
            self._q_slice = slice(torso.floating_positions_start(),
                                  torso.floating_positions_start() + 4)
            self._gyro_port = self.DeclareVectorInputPort("gyro_measurement", 3)
            self._accel_port = self.DeclareVectorInputPort("accel_measurement", 3)
            self._state_port = self.DeclareVectorInputPort(
                "plant_state", plant.num_multibody_states())
        else:
            self._poses_port = self.DeclareAbstractInputPort(
                "body_poses", AbstractValue.Make([RigidTransform()]))
            self._velocities_port = self.DeclareAbstractInputPort(
                "body_spatial_velocities", AbstractValue.Make([SpatialVelocity()]))
            self._accelerations_port = self.DeclareAbstractInputPort(
                "body_spatial_accelerations",
                AbstractValue.Make([SpatialAcceleration()]))
        self._omega_index = self.DeclareDiscreteState(3)
        self._accel_index = self.DeclareDiscreteState(3)
        self._quat_index = self.DeclareDiscreteState(np.array([1.0, 0, 0, 0]))
        self._rpy_index = self.DeclareDiscreteState(3)
        self._tick_index = self.DeclareDiscreteState(1)
        # Latency ring (declared only when on; the default Context is
        # unchanged): slot k mod latency_ticks holds tick k's outputs, initially
        # the outputs' initial values.
        self._ring_index = None
        if self._latency > 0:
            self._ring_index = self.DeclareDiscreteState(
                np.tile(_INITIAL_OUTPUTS, self._latency))
        # Faults (declared only when there are some): the outputs of the
        # previous tick after the faults (what stuck and dropout hold).
        self._faults = imu_faults(faults)
        self._last_index = (self.DeclareDiscreteState(_INITIAL_OUTPUTS.copy())
                            if self._faults else None)
        self.angular_velocity_port = self.DeclareStateOutputPort(
            "angular_velocity", self._omega_index)
        self.linear_acceleration_port = self.DeclareStateOutputPort(
            "linear_acceleration", self._accel_index)
        self.orientation_port = self.DeclareStateOutputPort(
            "orientation", self._quat_index)
        self.roll_pitch_yaw_port = self.DeclareStateOutputPort(
            "roll_pitch_yaw", self._rpy_index)
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=config.period, offset_sec=0.0, update=self._Update)

    def _true_readings(self, context) -> tuple[np.ndarray, np.ndarray, RotationMatrix]:
        """The ideal ω_T [rad/s], f_T [m/s²] and R_WT of this instant."""
        if self._measured:
            q = self._state_port.Eval(context)[self._q_slice]
            # R_WT as the plant's floating mobilizer forms it (the quaternion
            # normalized)
            R_WT = RotationMatrix(Quaternion(q / np.linalg.norm(q)))
            return (self._gyro_port.Eval(context), self._accel_port.Eval(context), R_WT)
        b = self._torso_index
        X_WT = self._poses_port.Eval(context)[b]
        V_WT = self._velocities_port.Eval(context)[b]
        A_WT = self._accelerations_port.Eval(context)[b]
        R_WT = X_WT.rotation()
        R_TW = R_WT.inverse()
        w_W = V_WT.rotational()
        # Acceleration of the accelerometer point A (rigidly on T).
        p_TA_W = R_WT.multiply(self.p_TA)
        a_WA = (A_WT.translational() + _cross(A_WT.rotational(), p_TA_W)
                + _cross(w_W, _cross(w_W, p_TA_W)))
        return R_TW.multiply(w_W), R_TW.multiply(a_WA - self._g_W), R_WT

    def _Update(self, context, discrete_state):
        cfg = self._config
        omega_T, f_T, R_WT = self._true_readings(context)

        tick = int(context.get_discrete_state(self._tick_index).get_value()[0])
        R_out = R_WT
        if (cfg.gyro_noise_std > 0.0 or cfg.accel_noise_std > 0.0
                or cfg.orientation_noise_std > 0.0):
            rng = _rng(self._seed, tick)
            n = rng.standard_normal(9)
            omega_T = omega_T + cfg.gyro_noise_std * n[0:3]
            f_T = f_T + cfg.accel_noise_std * n[3:6]
            if cfg.orientation_noise_std > 0.0:
                d = cfg.orientation_noise_std * n[6:9]
                R_out = R_WT @ RotationMatrix(RollPitchYaw(d))
        if self._R_bias is not None:
            R_out = R_out @ self._R_bias
        omega_T = omega_T + self._gyro_bias
        f_T = f_T + self._accel_bias
        q: Quaternion = R_out.ToQuaternion()
        outputs = (omega_T, f_T, q.wxyz(), RollPitchYaw(R_out).vector())
        if self._last_index is not None:
            now = self._apply_faults(context, np.concatenate(outputs))
            discrete_state.set_value(self._last_index, now)
            outputs = (now[0:3], now[3:6], now[6:10], now[10:13])
        if self._ring_index is not None:
            # Output the values of latency_ticks ago, store this tick's.
            ring = context.get_discrete_state(self._ring_index).get_value().copy()
            slot = (tick % self._latency) * _SLOT
            old = ring[slot:slot + _SLOT].copy()
            ring[slot:slot + _SLOT] = np.concatenate(outputs)
            discrete_state.set_value(self._ring_index, ring)
            outputs = (old[0:3], old[3:6], old[6:10], old[10:13])
        for index, value in zip((self._omega_index, self._accel_index,
                                 self._quat_index, self._rpy_index), outputs,
                                strict=True):
            discrete_state.set_value(index, value)
        discrete_state.set_value(self._tick_index, [tick + 1.0])

    def _apply_faults(self, context, now: np.ndarray) -> np.ndarray:
        """This tick's outputs (one ring slot) with the active faults applied."""
        t = context.get_time()
        last = context.get_discrete_state(self._last_index).get_value()
        for rows, kind, start, size in self._faults:
            if t < start - 1e-9:
                continue
            if kind == "dead":
                now[rows] = 0.0
            elif kind == "stuck":
                now[rows] = last[rows] if size is None else size
            elif kind == "drift":
                now[rows] += size * (t - start)
            elif t < start + size - 1e-9:  # dropout
                now[rows] = last[rows]
        return now


def add_imu(builder: DiagramBuilder, plant: MultibodyPlant, instance: ModelInstanceIndex,
            config: ImuConfig | None = None, *, seed: int = 0, faults=(),
            name: str = "imu") -> Imu:
    """Adds the torso IMU with its kinematics in C++: a Drake ``Gyroscope``
    (``<name>_gyroscope``) and ``Accelerometer`` (``<name>_accelerometer``,
    at the accelerometer point, with the plant's gravity) on the torso, and
    the :class:`Imu` (``inputs="measurements"``, named ``name``) that adds the
    noise, biases, faults and latency of ``config`` to their readings and the
    orientation from the plant state. Its outputs are the ``inputs="bodies"``
    Imu's (the same noise stream; the same values to rounding).

    Args:
        builder: the builder holding the finalized ``plant``.
        plant: the plant holding the NAO.
        instance: the NAO model instance.
        config, seed, faults: as for :class:`Imu`.
        name: the Imu's name in the diagram.

    Returns:
        The added :class:`Imu`.
    """
    imu = builder.AddNamedSystem(name, Imu(plant, instance, config, seed=seed,
                                           faults=faults, inputs="measurements"))
    torso = plant.GetBodyByName(nao_model.TORSO_BODY, instance)
    gyro = builder.AddNamedSystem(f"{name}_gyroscope", Gyroscope(torso, RigidTransform()))
    accel = builder.AddNamedSystem(f"{name}_accelerometer", Accelerometer(
        torso, RigidTransform(imu.p_TA), np.asarray(plant.gravity_field().gravity_vector())))
    for sensor in (gyro, accel):
        builder.Connect(plant.get_body_poses_output_port(), sensor.GetInputPort("body_poses"))
        builder.Connect(plant.get_body_spatial_velocities_output_port(),
                        sensor.GetInputPort("body_spatial_velocities"))
    builder.Connect(plant.get_body_spatial_accelerations_output_port(),
                    accel.GetInputPort("body_spatial_accelerations"))
    builder.Connect(gyro.get_output_port(), imu.GetInputPort("gyro_measurement"))
    builder.Connect(accel.get_output_port(), imu.GetInputPort("accel_measurement"))
    builder.Connect(plant.get_state_output_port(), imu.GetInputPort("plant_state"))
    return imu
