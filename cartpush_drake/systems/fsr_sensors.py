"""NAO's 8 foot force-sensitive resistors (FSRs), CoPs and measured ZMP.

Each FSR is one collision sphere of the NAO model (``l_fsr_front_left`` …,
radius 5 mm, bottom on the sole plane; ``cartpush_drake.robots.nao.FSR_NAMES``), so
the simulated reading of sensor k is the normal force of the point contacts
of that sphere, taken from the plant's contact results.  From the 8 readings
F_k and their world positions p_k the system computes

.. math::  \\mathrm{CoP} = \\frac{\\sum_k F_k\\, p_{k,xy}}{\\sum_k F_k}

per foot (``cop_left``, ``cop_right``) and over all 8 sensors (``zmp``: on
flat ground the CoP of all contact forces is the measured ZMP).  p_k is the
contact point reported by the plant; for a sensor that is not touching, p_k
is the sphere's lowest point from the ``body_poses`` input when that input is
connected (only matters when noise or bias make its reading non-zero), and the
sensor is left out of the CoP sums otherwise.

Everything is computed in a periodic discrete update (default 10 ms, NAO's
control period) and held in between (zero-order hold), so no Python runs at
the 1 kHz plant rate.  With the plant's default ``use_sampled_output_ports``
the contact results lag one plant step and are empty before the first step:
all outputs read 0 until the first tick after t = 0.

Unloaded feet: when the summed reading of a foot (all feet for ``zmp``) is
below ``FsrSensorsConfig.min_load``, its CoP output holds the last valid value
(0, 0 before the first valid one) — never NaN.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import LeafSystem

from cartpush_drake.robots import nao as nao_model

#: Order of the 8 FSR readings in ``fsr_forces``.
FSR_NAMES: tuple[str, ...] = nao_model.FSR_NAMES

#: Seed-sequence key of the random gain errors (the noise uses the tick number).
_GAIN_STREAM = 1 << 40


@dc.dataclass
class FsrSensorsConfig:
    """Sensor model of the FSRs (defaults: ideal sensors).

    The reading of sensor k is
    ``clip(quantise((1 + gain_error[k]) F_k + bias[k] + noise_std·n_k))``
    with n_k ~ N(0, 1) drawn from a generator seeded by the system's ``seed``
    and the tick number (reproducible, independent of the Context history).

    Args:
        period: Update period [s] (NAO's control period 0.01 s).
        noise_std: Standard deviation of the Gaussian noise per sensor [N].
        bias: Additive bias per sensor, 8 values in FSR_NAMES order [N]
            (empty = none).
        gain_error: Relative gain error per sensor, 8 values [-]
            (0.02 reads 2 % high; empty = none).
        gain_error_range: Random gain errors: each sensor's gain error is
            drawn once, uniform in ±``gain_error_range``, from the system's
            seed (a stream separate from the noise) and added to
            ``gain_error`` [-] (0.1: the ±10 % case; 0 = none).
        quantization: Resolution of the reading [N] (0 = continuous).
        clip_negative: Clamp readings at 0 N (an FSR cannot read tension).
        max_force: Saturation of each reading [N] (the NAO FSRs read
            0..25 N; default no saturation).
        min_load: Below this summed reading a CoP is held [N].
    """

    period: float = 0.01  # [s]
    noise_std: float = 0.0  # [N]
    bias: list[float] = dc.field(default_factory=list)  # [N], 8 values or empty
    gain_error: list[float] = dc.field(default_factory=list)  # [-], 8 values or empty
    gain_error_range: float = 0.0  # [-]
    quantization: float = 0.0  # [N]
    clip_negative: bool = False
    max_force: float = math.inf  # [N]
    min_load: float = 0.5  # [N]


class FsrSensors(LeafSystem):
    """Simulated NAO FSRs: 8 normal forces, per-foot CoPs and the ZMP.

    .. pydrake_system::

        name: FsrSensors
        input_ports:
        - contact_results
        - body_poses (optional)
        output_ports:
        - fsr_forces
        - cop_left
        - cop_right
        - zmp
        - foot_forces

    Ports:
        contact_results: ``plant.get_contact_results_output_port()``.
        body_poses: ``plant.get_body_poses_output_port()`` (optional; gives
            the position of FSRs that are not in contact).
        fsr_forces: 8 readings [N], order :data:`FSR_NAMES`.
        cop_left, cop_right: world (x, y) of each foot's CoP [m].
        zmp: world (x, y) of the CoP of all 8 readings [m].
        foot_forces: summed readings (left, right) [N].
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        scene_graph: SceneGraph,
        instance: ModelInstanceIndex,
        config: FsrSensorsConfig | None = None,
        *,
        seed: int = 0,
    ):
        """Builds the geometry-id → FSR-index map once.

        Args:
            plant: the finalized plant holding the NAO.
            scene_graph: the SceneGraph the plant is registered with.
            instance: the NAO model instance.
            config: sensor model; default ideal sensors every 0.01 s.
            seed: seed of the noise generator.
        """
        super().__init__()
        self._config = config = config or FsrSensorsConfig()
        n = len(FSR_NAMES)
        for field in ("bias", "gain_error"):
            values = getattr(config, field)
            if len(values) not in (0, n):
                raise ValueError(f"FsrSensorsConfig.{field} needs 0 or {n} values")
        self._bias = [float(b) for b in config.bias] or [0.0] * n
        self._gain = [1.0 + float(g) for g in config.gain_error] or [1.0] * n
        self._seed = int(seed)
        if config.gain_error_range > 0.0:
            r = float(config.gain_error_range)
            draw = np.random.default_rng((self._seed, _GAIN_STREAM)).uniform(-r, r, n)
            self._gain = [g + float(d) for g, d in zip(self._gain, draw, strict=True)]

        # geometry id -> FSR index, and each FSR's body index and lowest point
        # in its body frame (for FSRs without contact).
        inspector = scene_graph.model_inspector()
        model_name = plant.GetModelInstanceName(instance)
        index_of = {f"{model_name}::{name}": k for k, name in enumerate(FSR_NAMES)}
        self._index_of_geometry = {}
        self._body_index = [0] * n
        self._p_BF = [(0.0, 0.0, 0.0)] * n
        for body_name in (nao_model.LEFT_FOOT_BODY, nao_model.RIGHT_FOOT_BODY):
            body = plant.GetBodyByName(body_name, instance)
            for gid in plant.GetCollisionGeometriesForBody(body):
                k = index_of.get(inspector.GetName(gid))
                if k is None:
                    continue
                self._index_of_geometry[gid] = k
                self._body_index[k] = int(body.index())
                p = inspector.GetPoseInFrame(gid).translation()
                self._p_BF[k] = (p[0], p[1], p[2] - nao_model.FSR_RADIUS)
        if len(self._index_of_geometry) != n:
            raise ValueError(
                f"found {len(self._index_of_geometry)} of {n} FSR geometries"
            )

        # Ports and state.
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults())
        )
        self._poses_port = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()])
        )
        self._fsr_index = self.DeclareDiscreteState(n)
        self._cop_l_index = self.DeclareDiscreteState(2)
        self._cop_r_index = self.DeclareDiscreteState(2)
        self._zmp_index = self.DeclareDiscreteState(2)
        self._foot_index = self.DeclareDiscreteState(2)
        self._tick_index = self.DeclareDiscreteState(1)
        self.fsr_forces_port = self.DeclareStateOutputPort(
            "fsr_forces", self._fsr_index)
        self.cop_left_port = self.DeclareStateOutputPort(
            "cop_left", self._cop_l_index)
        self.cop_right_port = self.DeclareStateOutputPort(
            "cop_right", self._cop_r_index)
        self.zmp_port = self.DeclareStateOutputPort("zmp", self._zmp_index)
        self.foot_forces_port = self.DeclareStateOutputPort(
            "foot_forces", self._foot_index)
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=config.period, offset_sec=0.0, update=self._Update
        )

    @property
    def contact_results_input_port(self):
        """The ``contact_results`` input port."""
        return self._contact_port

    @property
    def body_poses_input_port(self):
        """The optional ``body_poses`` input port."""
        return self._poses_port

    @property
    def gains(self) -> list[float]:
        """The 8 sensor gains ``1 + gain error`` in use (incl. the random draw) [-]."""
        return list(self._gain)

    def _Update(self, context, discrete_state):
        cfg = self._config
        n = len(FSR_NAMES)
        force = [0.0] * n
        px = [0.0] * n
        py = [0.0] * n
        located = [False] * n
        results = self._contact_port.Eval(context)
        index_of = self._index_of_geometry
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            pair = info.point_pair()
            k = index_of.get(pair.id_A)
            if k is None:
                k = index_of.get(pair.id_B)
                if k is None:
                    continue
            # contact_force() acts on B, nhat_BA_W points from B into A: the
            # compressive normal force on the FSR is -f·nhat whichever side
            # the FSR is on.
            f = info.contact_force()
            nhat = pair.nhat_BA_W
            fn = -(f[0] * nhat[0] + f[1] * nhat[1] + f[2] * nhat[2])
            p = info.contact_point()
            # Several contacts of one sphere (e.g. ground and cart): the
            # position is their force-weighted mean.
            w_old = force[k]
            force[k] = w_old + fn
            if force[k] != 0.0:
                px[k] = (px[k] * w_old + p[0] * fn) / force[k]
                py[k] = (py[k] * w_old + p[1] * fn) / force[k]
            located[k] = True

        # Positions of FSRs without contact, from the kinematics if available.
        if not all(located) and self._poses_port.HasValue(context):
            poses = self._poses_port.Eval(context)
            for k in range(n):
                if not located[k]:
                    p = poses[self._body_index[k]].multiply(np.array(self._p_BF[k]))
                    px[k], py[k] = p[0], p[1]
                    located[k] = True

        # Sensor model.
        tick = int(context.get_discrete_state(self._tick_index).get_value()[0])
        if cfg.noise_std > 0.0:
            rng = np.random.default_rng((self._seed, tick))
            noise = (cfg.noise_std * rng.standard_normal(n)).tolist()
        else:
            noise = [0.0] * n
        reading = [0.0] * n
        for k in range(n):
            r = self._gain[k] * force[k] + self._bias[k] + noise[k]
            if cfg.quantization > 0.0:
                r = cfg.quantization * round(r / cfg.quantization)
            if cfg.clip_negative and r < 0.0:
                r = 0.0
            if r > cfg.max_force:
                r = cfg.max_force
            reading[k] = r

        def cop(ks, previous):
            total = sx = sy = 0.0
            for k in ks:
                if located[k]:
                    total += reading[k]
                    sx += reading[k] * px[k]
                    sy += reading[k] * py[k]
            if total < cfg.min_load:
                return previous
            return (sx / total, sy / total)

        left, right = range(0, 4), range(4, 8)
        state = context.get_discrete_state
        cop_l = cop(left, state(self._cop_l_index).get_value())
        cop_r = cop(right, state(self._cop_r_index).get_value())
        zmp = cop(range(n), state(self._zmp_index).get_value())
        discrete_state.set_value(self._fsr_index, reading)
        discrete_state.set_value(self._cop_l_index, list(cop_l))
        discrete_state.set_value(self._cop_r_index, list(cop_r))
        discrete_state.set_value(self._zmp_index, list(zmp))
        discrete_state.set_value(
            self._foot_index, [sum(reading[0:4]), sum(reading[4:8])])
        discrete_state.set_value(self._tick_index, [tick + 1.0])
