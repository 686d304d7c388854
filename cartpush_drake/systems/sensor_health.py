"""SensorHealthMonitor: stale sensor frames and a drifting gyrometer.

Two checks that the FSR fault detector (one implausible FSR among eight)
cannot make, run every ``period`` on what the controller reads:

**Stale frames.** A NAO's sensor values reach the controller as frames of the
foot boards (the 8 FSRs) and of the inertial unit; a lost frame leaves the
last values in place. A live, noisy sensor never repeats a reading bit for
bit from one tick to the next, so a frame whose every channel equals the
previous tick's is *stale*: nothing new was measured. Per group:

* ``fsr``: the 8 FSR readings (before the tare) all equal to the last tick's;
* ``imu``: the accelerometer's 3 readings all equal to the last tick's.

``sample_weight`` is 0 while either group is stale and for ``hold_ticks``
ticks after its last stale tick (the observer's filter still carries the
stale samples), 1 otherwise: the estimators' per-sample weight, so that a
dropout of the sensor frames is left out of the push averages instead of
being read as a steady push. With noise-free sensors (the ideal defaults) a
quantised reading can repeat while the robot stands still; such ticks are
then skipped too, which changes nothing that the estimators average (the
values are steady).

**Gyro drift.** The inertial unit's orientation (AngleX/AngleY, its own
filtered estimate) and the gyrometer measure the same rotation. Over the last
``gyro_window`` seconds the mean gyro rate about the torso's x and y axes
must match the change of roll and pitch over that window divided by its
length (small angles: body rates ≈ Euler rates). A residual beyond
``gyro_tolerance`` on either axis for ``gyro_confirm_ticks`` ticks in a row
flags the gyrometer (latched for the rest of the run). A stale IMU frame
restarts the window. Nothing in the
estimation uses the gyro rate, so the flag is diagnostic: it reaches the
metrics (``faults_detected``).

Outputs are state outputs (no feedthrough), updated every ``period``; the
first tick compares with the initial state (NaN: never stale).
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.systems.framework import LeafSystem

#: The readings compared per group: the FSRs (8), the accelerometer (3).
N_FSR, N_ACC = 8, 3


@dc.dataclass
class SensorHealthConfig:
    """Parameters of :class:`SensorHealthMonitor`.

    Args:
        period: update period [s] (the control period, 10 ms).
        hold_ticks: ticks after the last stale one with weight 0 [-].
        gyro_window: length of the gyro/orientation comparison [s].
        gyro_tolerance: largest ``|mean gyro rate − orientation rate|`` over the
            window, per axis [rad/s] (the orientation's 0.1° noise gives
            about 2.5 mrad/s over 1 s).
        gyro_confirm_ticks: ticks in a row beyond the tolerance before the
            gyrometer is flagged [-].
        warmup: no frame is judged stale before this time [s]: the sensor
            pipeline's first frames (its buffers filling, e.g. a latency of a
            tick repeating the first reading) are not a dropout.
    """

    period: float = 0.01  # [s]
    hold_ticks: int = 5  # [-]
    gyro_window: float = 1.0  # [s]
    gyro_tolerance: float = 0.015  # [rad/s]
    gyro_confirm_ticks: int = 20  # [-]
    warmup: float = 0.05  # [s]

    def validate(self) -> None:
        if not (self.period > 0 and self.hold_ticks >= 0 and self.gyro_window > self.period
                and self.gyro_tolerance > 0 and self.gyro_confirm_ticks >= 1
                and self.warmup >= 0):
            raise ValueError("SensorHealthConfig: period > 0, hold_ticks >= 0, gyro_window "
                             "> period, gyro_tolerance > 0, gyro_confirm_ticks >= 1 and "
                             "warmup >= 0 needed")


class SensorHealthMonitor(LeafSystem):
    """Stale FSR / IMU frames as a sample weight, and a gyro-drift flag.

    .. pydrake_system::

        name: SensorHealthMonitor
        input_ports:
        - fsr_forces
        - imu_linear_acceleration
        - imu_angular_velocity
        - imu_roll_pitch_yaw
        output_ports:
        - sample_weight
        - stale
        - gyro_fault

    Ports:
        fsr_forces: the 8 FSR readings [N] (``FsrSensors.fsr_forces``, before
            the tare).
        imu_linear_acceleration: the accelerometer [m/s²] (torso frame).
        imu_angular_velocity: the gyrometer [rad/s] (torso frame).
        imu_roll_pitch_yaw: the unit's orientation [rad] (torso in world).
        sample_weight: 1-vector in {0, 1} [-]: 0 while a group is stale and
            ``hold_ticks`` ticks after.
        stale: 2-vector [-]: 1 where the FSR / IMU frame of this tick was stale.
        gyro_fault: 1-vector [-]: 1 once the gyrometer is flagged.
    """

    def __init__(self, config: SensorHealthConfig | None = None):
        super().__init__()
        cfg = config or SensorHealthConfig()
        cfg.validate()
        self._cfg = cfg
        self._n = int(round(cfg.gyro_window / cfg.period))
        self.fsr_forces_input = self.DeclareVectorInputPort("fsr_forces", N_FSR)
        self.imu_linear_acceleration_input = self.DeclareVectorInputPort(
            "imu_linear_acceleration", N_ACC)
        self.imu_angular_velocity_input = self.DeclareVectorInputPort("imu_angular_velocity", 3)
        self.imu_roll_pitch_yaw_input = self.DeclareVectorInputPort("imu_roll_pitch_yaw", 3)
        # State: the last readings (NaN: none yet); ticks since each group's
        # last stale tick (large: never); the ring of the last n (ω_x, ω_y,
        # roll, pitch) and [ticks seen, ticks beyond tolerance]; the outputs.
        self._last = self.DeclareDiscreteState(np.full(N_FSR + N_ACC, np.nan))
        self._since = self.DeclareDiscreteState(np.full(2, 1e9))
        self._ring = self.DeclareDiscreteState(np.zeros(4 * self._n))
        self._count = self.DeclareDiscreteState(np.zeros(2))
        self._weight = self.DeclareDiscreteState(np.ones(1))
        self._stale = self.DeclareDiscreteState(np.zeros(2))
        self._gyro = self.DeclareDiscreteState(np.zeros(1))
        self.sample_weight_output = self.DeclareStateOutputPort("sample_weight", self._weight)
        self.stale_output = self.DeclareStateOutputPort("stale", self._stale)
        self.gyro_fault_output = self.DeclareStateOutputPort("gyro_fault", self._gyro)
        self.DeclarePeriodicDiscreteUpdateEvent(cfg.period, 0.0, self._update)

    def _update(self, context, discrete_state):
        cfg, n = self._cfg, self._n
        now = np.concatenate([self.fsr_forces_input.Eval(context),
                              self.imu_linear_acceleration_input.Eval(context)])
        last = context.get_discrete_state(self._last).get_value()
        stale = np.array([np.array_equal(now[:N_FSR], last[:N_FSR]),
                          np.array_equal(now[N_FSR:], last[N_FSR:])], dtype=float)
        if context.get_time() < cfg.warmup:
            stale[:] = 0.0
        since = np.where(stale > 0, 0.0,
                         context.get_discrete_state(self._since).get_value() + 1.0)
        discrete_state.get_mutable_vector(self._last).SetFromVector(now)
        discrete_state.get_mutable_vector(self._since).SetFromVector(since)
        discrete_state.get_mutable_vector(self._stale).SetFromVector(stale)
        discrete_state.get_mutable_vector(self._weight).SetFromVector(
            [0.0 if since.min() <= cfg.hold_ticks else 1.0])

        # Gyro: the ring holds n ticks of (ω_x, ω_y, roll, pitch), oldest first.
        sample = np.concatenate([self.imu_angular_velocity_input.Eval(context)[:2],
                                 self.imu_roll_pitch_yaw_input.Eval(context)[:2]])
        ring = context.get_discrete_state(self._ring).get_value().reshape(n, 4)
        ring = np.vstack([ring[1:], sample])
        seen, beyond = context.get_discrete_state(self._count).get_value()
        seen = 0.0 if stale[1] else min(seen + 1.0, float(n))  # a stale IMU restarts it
        beyond = 0.0 if stale[1] else beyond
        if seen >= n:  # a full window: the mean rate against the angle change
            residual = ring[1:, :2].mean(axis=0) - (ring[-1, 2:] - ring[0, 2:]) / (
                (n - 1) * cfg.period)
            beyond = beyond + 1.0 if np.max(np.abs(residual)) > cfg.gyro_tolerance else 0.0
        discrete_state.get_mutable_vector(self._ring).SetFromVector(ring.ravel())
        discrete_state.get_mutable_vector(self._count).SetFromVector([seen, beyond])
        if beyond >= cfg.gyro_confirm_ticks:
            discrete_state.get_mutable_vector(self._gyro).SetFromVector([1.0])

