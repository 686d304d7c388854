"""ForceObserver: the push on the hands from the ZMP, the CoM and its acceleration."""


import dataclasses as dc
import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from cartpush_drake.dynamics import GRAVITY, LeverArmConfig


@dc.dataclass
class ForceObserverConfig:
    """Parameters of the force observer.

    Args:
        robot_mass: M_c [kg].
        com_height: Z_c, used as the CoM height when ``use_measured_height``
            is false and as the lever arm with ``lever_arm.source: com_height``.
        lever_arm: the lever arm of the moment balance: ``hand_height`` (the
            ``lever_arm`` input, the measured hand height; the default),
            ``com_height`` (the paper's form, the push at Z_c) or ``value``.
        use_measured_height: use the measured CoM height ``c_z`` in the
            moment balance instead of ``com_height``.
        vertical_load: the vertical ground force of the moment balance:
            "model" (M_c g, the paper's form) or "measured" (the
            ``vertical_force`` input, the FSR total: right when the hands
            rest on the handle or the robot's mass is not the model's, since
            the ZMP moves by ΔF z_h / N for the load N the feet carry).
        time_constant: first-order low-pass of ``force_estimate`` [s]
            (``estimate = "lowpass"``).
        estimate: what ``force_estimate`` is: "lowpass" (the low-passed moment
            balance) or "kalman" (a Kalman filter per axis on the pendulum
            with a force state, see :class:`ForceObserver`).
        kf_jerk_std: KF: white-jerk intensity of the CoM [m/s³·√s].
        kf_force_std: KF: random-walk intensity of the push [N/√s].
        kf_com_std: KF: noise of the measured CoM [m].
        kf_zmp_std: KF: noise of the measured ZMP [m].
        kf_acc_std: KF: noise of the measured CoM acceleration [m/s²].
        gravity: g [m/s²].
        slope_deg: the uniform slope θ the robot stands on, positive = uphill
            along +x [deg] (the control stack sets it from ``floor.slope_deg``
            on an ``incline`` floor: a planned, known slope). The inputs are in
            the slope's frame (x along the slope, z its normal), where gravity
            is ``g (−sin θ, 0, −cos θ)``; 0 is level ground (the paper's form).
    """

    robot_mass: float = 5.305  # [kg]
    com_height: float = 0.26  # [m]
    lever_arm: LeverArmConfig = dc.field(
        default_factory=lambda: LeverArmConfig(source="hand_height"))
    use_measured_height: bool = True
    vertical_load: str = "model"
    time_constant: float = 0.1  # [s]
    estimate: str = "lowpass"
    kf_jerk_std: float = 30.0  # [m/s³ √s]
    kf_force_std: float = 2.0  # [N/√s]
    kf_com_std: float = 0.002  # [m]
    kf_zmp_std: float = 0.01  # [m]
    kf_acc_std: float = 0.1  # [m/s²]
    gravity: float = GRAVITY  # [m/s²]
    slope_deg: float = 0.0  # [deg]

    def validate(self) -> None:
        self.lever_arm.validate("observer.lever_arm")
        if not abs(self.slope_deg) < 30:
            raise ValueError(f"observer.slope_deg must be within ±30°, got {self.slope_deg}")
        if self.robot_mass <= 0 or self.com_height <= 0 or self.time_constant < 0:
            raise ValueError("observer robot_mass, com_height > 0 and time_constant >= 0")
        if self.estimate not in ("lowpass", "kalman"):
            raise ValueError(f"observer.estimate must be lowpass|kalman, got {self.estimate!r}")
        stds = (self.kf_jerk_std, self.kf_force_std, self.kf_com_std, self.kf_zmp_std,
                self.kf_acc_std)
        if min(stds) <= 0:
            raise ValueError("observer.kf_*_std must be > 0")
        if self.vertical_load not in ("model", "measured"):
            raise ValueError("observer.vertical_load must be model|measured, got "
                             f"{self.vertical_load!r}")


class ForceObserver(LeafSystem):
    """The push on the hands from the measured ZMP, CoM and CoM acceleration.

    ``force_raw`` is the moment balance about the ZMP, per tick,
    ``F = [N (c − p) − M_c c_z c̈] / z_h`` per axis, with ``N = M_c g`` or,
    with ``vertical_load: measured``, the measured vertical force (x: the push along the
    walking direction; y for completeness), from the measured ZMP ``p``, the
    CoM ``c`` (height ``c_z``), its acceleration ``c̈`` and the lever arm
    ``z_h``. Sign: positive F_x is the cart pushing the robot *backwards*,
    i.e. the force the robot must push with. Whole-step window means of
    ``force_raw`` are what the :class:`MassEstimator` uses.

    On a uniform slope θ (``slope_deg``; every input in the slope's frame,
    where gravity is ``g_W = g (−sin θ, 0, −cos θ)``) the moment about the ZMP
    (y axis) of gravity on the robot's CoM is ``M_c g cos θ (c_x − p_x) −
    M_c g sin θ c_z``: the along-slope component of gravity acts on the CoM
    at the height ``c_z``, like an inertial term. With the push ``−F`` at the
    hands (height ``z_h``) and the point-mass rate of angular momentum
    ``M_c c_z c̈_x`` the balance is

        ``F_x = [N (c_x − p_x) − M_c c_z (c̈_x + g sin θ)] / z_h``,
        ``F_y = [N (c_y − p_y) − M_c c_z c̈_y] / z_h``,

    with ``N = M_c g cos θ`` (the normal load; ``vertical_load: measured``:
    the FSR total, which reads it). θ = 0 is the level form above, with the
    same arithmetic (cos 0 = 1, sin 0 = 0 exactly).

    ``force_estimate`` is a continuous estimate: either ``force_raw``
    low-passed, or (``estimate = "kalman"``) a linear Kalman filter per axis on
    the state ``[c, ċ, c̈, F]`` (white jerk, random-walk force) with the
    measurements ``c``, ``c̈`` and ``p = c − (M_c c_z/N) c̈ − z_h F/N``; its
    state and covariance live in the Context's discrete state.

    .. pydrake_system::

        name: ForceObserver
        input_ports:
        - zmp_measured
        - com_measured
        - com_acc_measured
        - lever_arm
        - vertical_force (with vertical_load measured)
        output_ports:
        - force_raw
        - force_estimate

    A sample without a valid lever arm (≤ 1 cm, e.g. before the sensors'
    first tick), with a measured vertical force below half the model weight,
    or with a non-finite input is skipped: the state holds.

    Ports:
        zmp_measured: measured ZMP (x, y) [m], world frame.
        com_measured: CoM (x, y, z) [m], world frame (only ``c − p`` and
            ``c_z`` matter, so a common offset cancels).
        com_acc_measured: CoM acceleration (x, y, z) [m/s²], world (slope)
            frame, gravity removed (the kinematic acceleration).
        lever_arm: height of the push above the ZMP plane [m].
        vertical_force: the measured vertical ground force N [N] (the FSR
            total; declared only with ``vertical_load: measured``).
        force_raw: the per-tick estimate (F_x, F_y) [N].
        force_estimate: the low-passed estimate (F_x, F_y) [N].
    """

    def __init__(self, config: ForceObserverConfig, period: float = 0.01):
        super().__init__()
        config.validate()
        self._c = config
        self._period = period
        th = math.radians(config.slope_deg)
        #: gravity's normal and along-slope magnitudes g cos θ, g sin θ [m/s²]
        #: (exactly g and 0 on level ground)
        self._g_n = config.gravity * math.cos(th)
        self._g_t = config.gravity * math.sin(th)
        self.zmp_measured_input = self.DeclareVectorInputPort("zmp_measured", 2)
        self.com_measured_input = self.DeclareVectorInputPort("com_measured", 3)
        self.com_acc_measured_input = self.DeclareVectorInputPort("com_acc_measured", 3)
        self.lever_arm_input = self.DeclareVectorInputPort("lever_arm", 1)
        self.vertical_force_input = (self.DeclareVectorInputPort("vertical_force", 1)
                                     if config.vertical_load == "measured" else None)
        self._raw_index = self.DeclareDiscreteState(2)
        self._filtered_index = self.DeclareDiscreteState(2)
        self._started_index = self.DeclareDiscreteState(1)
        # Kalman filter: per axis the state [c, ċ, c̈, F] and its 4×4 covariance
        self._kf_x_index = self.DeclareDiscreteState(8)
        self._kf_P_index = self.DeclareDiscreteState(32)
        T = period
        self._A = np.array([[1, T, T * T / 2, 0], [0, 1, T, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
        qj, qf = config.kf_jerk_std**2, config.kf_force_std**2
        Q = np.zeros((4, 4))
        Q[:3, :3] = qj * np.array([[T**5 / 20, T**4 / 8, T**3 / 6],
                                   [T**4 / 8, T**3 / 3, T**2 / 2],
                                   [T**3 / 6, T**2 / 2, T]])
        Q[3, 3] = qf * T
        self._Q = Q
        self._R = np.diag([config.kf_com_std**2, config.kf_zmp_std**2, config.kf_acc_std**2])
        self._P0 = np.diag([1e-4, 1e-2, 1.0, 100.0])
        self.force_raw_output = self.DeclareStateOutputPort("force_raw", self._raw_index)
        self.force_estimate_output = self.DeclareStateOutputPort(
            "force_estimate", self._filtered_index
        )
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=period, offset_sec=0.0, update=self._Update
        )

    def lever_arm(self, measured: float) -> float:
        """The lever arm used [m], given the ``lever_arm`` input ``measured``."""
        la = self._c.lever_arm
        if la.source == "hand_height":
            return float(measured)
        return self._c.com_height if la.source == "com_height" else la.value

    def instantaneous_force(self, p, c, cdd, lever, vertical=None) -> np.ndarray:
        """The moment-balance force (x, y) [N] for one sample (see class doc);
        ``vertical`` is the measured vertical force N [N] (None: M_c g)."""
        cfg = self._c
        z_h = self.lever_arm(lever)
        c_z = float(c[2]) if cfg.use_measured_height else cfg.com_height
        m = cfg.robot_mass
        a_x = cdd[0] + self._g_t  # c̈_x + g sin θ (c̈_x on level ground)
        if vertical is None:  # N = M_c g cos θ (the arithmetic of the paper's form)
            g = self._g_n
            return np.array([m * (g * (c[0] - p[0]) - c_z * a_x) / z_h,
                             m * (g * (c[1] - p[1]) - c_z * cdd[1]) / z_h])
        n = float(vertical)
        return np.array([(n * (c[0] - p[0]) - m * c_z * a_x) / z_h,
                         (n * (c[1] - p[1]) - m * c_z * cdd[1]) / z_h])

    def _kalman(self, context, discrete_state, started, p, c, cdd, lever,
                vertical=None) -> np.ndarray:
        """One predict + update of both axes' filters; returns their F (x, y)."""
        cfg = self._c
        z_h = self.lever_arm(lever)
        c_z = float(c[2]) if cfg.use_measured_height else cfg.com_height
        n = cfg.robot_mass * self._g_n if vertical is None else float(vertical)
        X = context.get_discrete_state(self._kf_x_index).get_value().reshape(2, 4).copy()
        P = context.get_discrete_state(self._kf_P_index).get_value().reshape(2, 4, 4).copy()
        g = self._g_n
        if vertical is None:  # N = M_c g cos θ (the arithmetic of the paper's form)
            row = [1.0, 0, -c_z / g, -z_h / (cfg.robot_mass * g)]
        else:
            row = [1.0, 0, -cfg.robot_mass * c_z / n, -z_h / n]
        H = np.array([[1.0, 0, 0, 0], row, [0, 0, 1.0, 0]])
        # p = c − (M c_z/N)(c̈ + g sin θ) − z_h F/N: the slope's known part
        # −(M c_z/N) g sin θ of the x ZMP is taken off the measurement
        p_shift = (-row[2] * self._g_t, 0.0)
        for a in range(2):
            if not started:
                X[a] = [c[a], 0.0, cdd[a], 0.0]
                P[a] = self._P0
            else:
                X[a] = self._A @ X[a]
                P[a] = self._A @ P[a] @ self._A.T + self._Q
            y = np.array([c[a], p[a] + p_shift[a], cdd[a]]) - H @ X[a]
            S = H @ P[a] @ H.T + self._R
            K = np.linalg.solve(S, H @ P[a]).T
            X[a] = X[a] + K @ y
            P[a] = (np.eye(4) - K @ H) @ P[a]
            P[a] = 0.5 * (P[a] + P[a].T)
        discrete_state.set_value(self._kf_x_index, X.ravel())
        discrete_state.set_value(self._kf_P_index, P.ravel())
        return X[:, 3].copy()

    def _Update(self, context, discrete_state):
        p = self.zmp_measured_input.Eval(context)
        c = self.com_measured_input.Eval(context)
        cdd = self.com_acc_measured_input.Eval(context)
        lever = self.lever_arm_input.Eval(context)[0]
        z_h = self.lever_arm(lever)
        vertical = None
        if self.vertical_force_input is not None:
            vertical = float(self.vertical_force_input.Eval(context)[0])
            if not vertical > 0.5 * self._c.robot_mass * self._c.gravity:
                return  # no plausible foot load (before the FSRs' first tick): hold
        if not (z_h > 0.01 and all(math.isfinite(v) for v in (*p.tolist(), *c.tolist(),
                                                                *cdd.tolist()))):
            return  # no valid sample yet (sensors before their first tick): hold
        f = self.instantaneous_force(p, c, cdd, lever, vertical)
        started = context.get_discrete_state(self._started_index).get_value()[0] > 0
        if self._c.estimate == "kalman":
            estimate = self._kalman(context, discrete_state, started, p, c, cdd, lever,
                                    vertical)
        else:
            prev = context.get_discrete_state(self._filtered_index).get_value()
            tau = self._c.time_constant
            alpha = 1.0 if (tau <= 0 or not started) else self._period / (tau + self._period)
            estimate = prev + alpha * (f - prev)
        discrete_state.set_value(self._raw_index, f)
        discrete_state.set_value(self._filtered_index, estimate)
        discrete_state.set_value(self._started_index, [1.0])
