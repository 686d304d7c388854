"""ForceObserver: the push on the hands from the ZMP, the CoM and its acceleration."""


import dataclasses as dc

import numpy as np
from pydrake.systems.framework import LeafSystem

from cartpush_drake.dynamics import GRAVITY


@dc.dataclass
class ForceObserverConfig:
    """Parameters of the force observer.

    Args:
        robot_mass: M_c [kg].
        com_height: Z_c, used as the CoM height when ``use_measured_height``
            is false and as the lever arm with ``lever_arm_source = "com_height"``.
        lever_arm_source: "measured" (the ``lever_arm`` input: the hand height,
            which the multibody experiments found right) or "com_height" (the
            paper's form, the push at Z_c).
        use_measured_height: use the measured CoM height ``c_z`` in the
            moment balance instead of ``com_height``.
        time_constant: first-order low-pass of ``force_estimate`` [s].
        gravity: g [m/s²].
    """

    robot_mass: float = 5.305  # [kg]
    com_height: float = 0.26  # [m]
    lever_arm_source: str = "measured"
    use_measured_height: bool = True
    time_constant: float = 0.1  # [s]
    gravity: float = GRAVITY  # [m/s²]

    def validate(self) -> None:
        if self.lever_arm_source not in ("measured", "com_height"):
            raise ValueError(
                "observer.lever_arm_source must be measured|com_height, "
                f"got {self.lever_arm_source!r}"
            )
        if self.robot_mass <= 0 or self.com_height <= 0 or self.time_constant < 0:
            raise ValueError("observer robot_mass, com_height > 0 and time_constant >= 0")


class ForceObserver(LeafSystem):
    """Moment balance about the measured ZMP, per tick, then low-passed.

    ``F = M_c [g (c − p) − c_z c̈] / z_h`` per axis (x: the push along the
    walking direction; y for completeness), from the measured ZMP ``p``, the
    CoM ``c`` (height ``c_z``), its acceleration ``c̈`` and the lever arm
    ``z_h``. Sign: positive F_x is the cart pushing the robot *backwards*,
    i.e. the force the robot must push with.

    .. pydrake_system::

        name: ForceObserver
        input_ports:
        - zmp_measured
        - com_measured
        - com_acc_measured
        - lever_arm
        output_ports:
        - force_raw
        - force_estimate

    Ports:
        zmp_measured: measured ZMP (x, y) [m], world frame.
        com_measured: CoM (x, y, z) [m], world frame (only ``c − p`` and
            ``c_z`` matter, so a common offset cancels).
        com_acc_measured: CoM acceleration (x, y, z) [m/s²].
        lever_arm: height of the push above the ZMP plane [m].
        force_raw: the per-tick estimate (F_x, F_y) [N].
        force_estimate: the low-passed estimate (F_x, F_y) [N].
    """

    def __init__(self, config: ForceObserverConfig, period: float = 0.01):
        super().__init__()
        config.validate()
        self._c = config
        self._period = period
        self.zmp_measured_input = self.DeclareVectorInputPort("zmp_measured", 2)
        self.com_measured_input = self.DeclareVectorInputPort("com_measured", 3)
        self.com_acc_measured_input = self.DeclareVectorInputPort("com_acc_measured", 3)
        self.lever_arm_input = self.DeclareVectorInputPort("lever_arm", 1)
        self._raw_index = self.DeclareDiscreteState(2)
        self._filtered_index = self.DeclareDiscreteState(2)
        self._started_index = self.DeclareDiscreteState(1)
        self.force_raw_output = self.DeclareStateOutputPort("force_raw", self._raw_index)
        self.force_estimate_output = self.DeclareStateOutputPort(
            "force_estimate", self._filtered_index
        )
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=period, offset_sec=0.0, update=self._Update
        )

    def instantaneous_force(self, p, c, cdd, lever) -> np.ndarray:
        """The moment-balance force (x, y) [N] for one sample (see class doc)."""
        cfg = self._c
        z_h = cfg.com_height if cfg.lever_arm_source == "com_height" else float(lever)
        c_z = float(c[2]) if cfg.use_measured_height else cfg.com_height
        g = cfg.gravity
        return np.array(
            [
                cfg.robot_mass * (g * (c[0] - p[0]) - c_z * cdd[0]) / z_h,
                cfg.robot_mass * (g * (c[1] - p[1]) - c_z * cdd[1]) / z_h,
            ]
        )

    def _Update(self, context, discrete_state):
        f = self.instantaneous_force(
            self.zmp_measured_input.Eval(context),
            self.com_measured_input.Eval(context),
            self.com_acc_measured_input.Eval(context),
            self.lever_arm_input.Eval(context)[0],
        )
        prev = context.get_discrete_state(self._filtered_index).get_value()
        started = context.get_discrete_state(self._started_index).get_value()[0] > 0
        tau = self._c.time_constant
        alpha = 1.0 if (tau <= 0 or not started) else self._period / (tau + self._period)
        discrete_state.set_value(self._raw_index, f)
        discrete_state.set_value(self._filtered_index, prev + alpha * (f - prev))
        discrete_state.set_value(self._started_index, [1.0])
