"""JointEncoders: the quantised joint angles a NAO's magnetic rotary encoders report.

The NAO's joints carry 12-bit magnetic rotary encoders (MRE): one count is
2π/4096 rad = 0.0879° (``ENCODER_12BIT``). This system quantises the 26 joint
angles that the encoder selector (:meth:`KinematicCom.encoder_selector`)
picks out of the NAO's state, ``q_meas = res · round((q + offset) / res)``.

The output is computed when it is pulled (no state, no event): in the
multibody diagram only :class:`KinematicCom` reads it, in its 10 ms update, so
no Python runs at the plant rate.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

#: One count of a 12-bit encoder [rad] (0.0879°).
ENCODER_12BIT = 2.0 * math.pi / 4096


@dc.dataclass
class EncoderConfig:
    """Joint-encoder model (defaults: ideal encoders).

    Args:
        resolution: one encoder count [rad]; 0 = continuous. The NAO's 12-bit
            MREs: ``2π/4096 = 0.001534`` rad (0.0879°).
        offset: a constant calibration offset per joint, 26 values in
            ``nao.JOINT_NAMES`` order [rad], or empty (none).
    """

    resolution: float = 0.0  # [rad]
    offset: list[float] = dc.field(default_factory=list)  # [rad]

    @property
    def active(self) -> bool:
        """Whether the model changes the angles at all."""
        return self.resolution > 0.0 or any(o != 0.0 for o in self.offset)


class JointEncoders(LeafSystem):
    """Quantised (and offset) joint angles.

    .. pydrake_system::

        name: JointEncoders
        input_ports:
        - joint_positions_true
        output_ports:
        - joint_positions

    Ports:
        joint_positions_true: the true joint angles [rad] (``n`` values).
        joint_positions: the encoder readings [rad] (``n`` values).

    Args:
        n: number of joints.
        config: the encoder model.
    """

    def __init__(self, n: int, config: EncoderConfig | None = None):
        super().__init__()
        self._config = config = config or EncoderConfig()
        if config.resolution < 0:
            raise ValueError("EncoderConfig.resolution must be >= 0")
        if len(config.offset) not in (0, n):
            raise ValueError(f"EncoderConfig.offset needs 0 or {n} values")
        self._offset = np.asarray(config.offset or [0.0] * n, dtype=float)
        self._res = float(config.resolution)
        self.joint_positions_true_input = self.DeclareVectorInputPort(
            "joint_positions_true", n)
        self.joint_positions_output = self.DeclareVectorOutputPort(
            "joint_positions", BasicVector(n), self._Calc)

    def quantize(self, q) -> np.ndarray:
        """The reading of the true angles ``q`` [rad]."""
        q = np.asarray(q, dtype=float) + self._offset
        if self._res > 0.0:
            q = self._res * np.round(q / self._res)
        return q

    def _Calc(self, context, output):
        output.SetFromVector(self.quantize(self.joint_positions_true_input.Eval(context)))
