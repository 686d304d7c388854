"""NAO's 8 foot force-sensitive resistors (FSRs): readings, and their world CoPs and ZMP.

A plant-side sensor model: the robot side reads its ``fsr_forces`` only (the
readings). Its CoPs and ZMP are placed at the simulated robot's true contact
points and foot poses, ground truth of what the readings measure, for
evaluation; the FSR ZMP a NAO computes itself, from the readings, its
encoders, its IMU and its footstep plan, is
:class:`~cartpush_drake.systems.fsr_zmp.FsrZmp`'s.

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

Plate soles (``sole="plate"``, for a NAO from ``add_nao(..., sole="plate")``
whose feet touch the floor at the sole corners): each foot's contact normal
force F and CoP give its 4 true forces ``w_k F``, w_k the bilinear shares of
that CoP over the foot's FSR sites, clamped to their quadrilateral
(:func:`~cartpush_drake.systems.fsr_models.plate_weights`); p_k are the FSR
sites on the sole plane in world from ``body_poses`` (required).  The FSRs'
CoP equals the contact CoP while that is inside the FSR quadrilateral.
Nonlinearity, hysteresis and latency (off by default): see FsrSensorsConfig.

Faults (``faults``: the scenario's ``sensors.faults`` of an FSR or a dropout
of ``all``, see its ``SensorFault``) replace a reading after the sensor model,
before the latency (the CoPs, ZMP, foot forces carry them), from the first tick
at or after ``start``; only with faults is a state declared.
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

from cartpush_drake.estimation import FAULT_KINDS
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.systems import fsr_models
from cartpush_drake.systems.contact_forces import fsr_geometries, point_contact_loads

#: Order of the 8 FSR readings in ``fsr_forces``.
FSR_NAMES: tuple[str, ...] = nao_model.FSR_NAMES

#: Seed-sequence key of the random gain errors (the noise uses the tick number).
_GAIN_STREAM = 1 << 40
#: Values of ``FsrSensorsConfig.sole``.
SOLES = ("spheres", "plate")
#: Output values per tick in the latency ring buffer: fsr_forces (8),
#: cop_left, cop_right, zmp, foot_forces (2 each).
_SLOT = 16


@dc.dataclass
class FsrSensorsConfig:
    """Sensor model of the FSRs (defaults: ideal sensors).

    The reading of sensor k is
    ``clip(quantise((1 + gain_error[k]) H(N(F_k)) + bias[k] + noise_std·n_k))``
    with n_k ~ N(0, 1) drawn from a generator seeded by the system's ``seed``
    and the tick number (reproducible, independent of the Context history),
    N the element's nonlinearity ``N(F) = F (1 + nonlinearity·F/full_scale)``
    and H its hysteresis, a play operator ``y = clamp(y_prev, N − w/2,
    N + w/2)`` with ``w = hysteresis·full_scale`` (y_prev in the Context,
    initially 0).  N and H are the identity when their terms are 0.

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
        latency_ticks: Every output is the one computed this many ticks
            (``period``) earlier [-] (0 = none; zeros until the first).
        nonlinearity: Relative error of the quadratic characteristic at
            ``full_scale`` [-] (0.05: 5 % high at full scale, 2.5 % at half).
        hysteresis: Hysteresis loop width as a fraction of ``full_scale`` [-].
        full_scale: The element's range [N] (NAO: 25); scales ``nonlinearity``
            and ``hysteresis`` only (saturation is ``max_force``).
        sole: "spheres" (each FSR reads its sphere's contact force) or
            "plate" (the rigid-plate distribution above; a NAO added with
            ``sole="plate"``, body_poses connected).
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
    latency_ticks: int = 0  # [ticks of period]
    nonlinearity: float = 0.0  # [-]
    hysteresis: float = 0.0  # [-], fraction of full_scale
    full_scale: float = 25.0  # [N]
    sole: str = "spheres"  # "spheres" or "plate"


def fsr_faults(faults) -> list[tuple[tuple[int, ...], str, float, float | None]]:
    """``(FSR indices, kind, start, size)`` of the FSR ones among the ``SensorFault`` entries."""
    ks = {name: (k,) for k, name in enumerate(FSR_NAMES)} | {"all": tuple(range(len(FSR_NAMES)))}
    return [(ks[f.sensor], f.kind, float(f.start), None if f.size is None else float(f.size))
            for f in faults or ()
            if f.sensor in FSR_NAMES or (f.sensor, f.kind) == ("all", "dropout")]


def apply_faults(faults, t: float, reading: list[float], last) -> list[float]:
    """``reading`` [N] with the ``faults`` active at ``t`` [s] (``last``: the last output)."""
    for ks, kind, start, size in faults:
        for k in ks if t >= start - 1e-9 else ():
            if kind == "drift":
                reading[k] += size * (t - start)
            elif kind != "dropout" or t < start + size - 1e-9:
                reading[k] = 0.0 if kind == "dead" else (
                    size if kind == "stuck" and size is not None else float(last[k]))
    return reading


class FsrSensors(LeafSystem):
    """Simulated NAO FSRs: 8 normal forces, per-foot CoPs and the ZMP.

    .. pydrake_system::

        name: FsrSensors
        input_ports:
        - contact_results
        - body_poses (optional)
        - fsr_contacts (optional)
        output_ports:
        - fsr_forces
        - cop_left
        - cop_right
        - zmp
        - foot_forces

    Ports:
        contact_results: ``plant.get_contact_results_output_port()``.
        body_poses: ``plant.get_body_poses_output_port()`` (optional with
            ``sole="spheres"``, where it gives the position of FSRs that are
            not in contact; required with ``sole="plate"``).
        fsr_contacts: optional, in place of ``contact_results`` (spheres):
            the FSR spheres' forces and contact points of a
            :class:`~cartpush_drake.systems.contact_forces.ContactForces`
            that also serves the wheels (one pass over the contacts; the same
            values).
        fsr_forces: 8 readings [N], order :data:`FSR_NAMES`.
        cop_left, cop_right: world (x, y) of each foot's CoP [m] (at the true
            contact points: evaluation only).
        zmp: world (x, y) of the CoP of all 8 readings [m] (evaluation only).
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
        faults=(),
    ):
        """Builds the geometry-id → FSR-index map (plate sole: the foot-body
        → foot map) once.

        Args:
            plant: the finalized plant holding the NAO.
            scene_graph: the SceneGraph the plant is registered with.
            instance: the NAO model instance.
            config: sensor model; default ideal sensors every 0.01 s.
            seed: seed of the noise generator.
            faults: the scenario's ``sensors.faults`` (others' are ignored).
        """
        super().__init__()
        self._config = config = config or FsrSensorsConfig()
        fsr_models.check_config(config, SOLES)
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

        self._plate = config.sole == "plate"
        if self._plate:
            self._init_plate(plant, instance)
        else:
            self._init_spheres(plant, scene_graph, instance)

        # Ports and state.
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults())
        )
        self._poses_port = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()])
        )
        self._fsr_contacts_port = self.DeclareVectorInputPort("fsr_contacts", 4 * n)
        self._fsr_index = self.DeclareDiscreteState(n)
        self._cop_l_index = self.DeclareDiscreteState(2)
        self._cop_r_index = self.DeclareDiscreteState(2)
        self._zmp_index = self.DeclareDiscreteState(2)
        self._foot_index = self.DeclareDiscreteState(2)
        self._tick_index = self.DeclareDiscreteState(1)
        # Declared only when on (the default Context is unchanged): the play
        # operators' outputs [N] and the latency ring (slot k mod latency
        # holds tick k's outputs).
        self._width = float(config.hysteresis) * float(config.full_scale)
        self._play_index = self.DeclareDiscreteState(n) if self._width > 0 else None
        self._latency = int(config.latency_ticks)
        self._ring_index = (self.DeclareDiscreteState(self._latency * _SLOT)
                            if self._latency > 0 else None)
        self._faults = fsr_faults(faults)  # + the last readings output (stuck, dropout)
        if any(f[1] not in FAULT_KINDS for f in self._faults):
            raise ValueError(f"FsrSensors: fault kinds are {'|'.join(FAULT_KINDS)}")
        self._last_index = self.DeclareDiscreteState(n) if self._faults else None
        self.fsr_forces_port = self.DeclareStateOutputPort("fsr_forces", self._fsr_index)
        self.cop_left_port = self.DeclareStateOutputPort("cop_left", self._cop_l_index)
        self.cop_right_port = self.DeclareStateOutputPort("cop_right", self._cop_r_index)
        self.zmp_port = self.DeclareStateOutputPort("zmp", self._zmp_index)
        self.foot_forces_port = self.DeclareStateOutputPort("foot_forces", self._foot_index)
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=config.period, offset_sec=0.0, update=self._Update
        )

    def _init_spheres(self, plant, scene_graph, instance):
        """geometry id -> FSR index, and each FSR's body index and lowest point
        in its body frame (for FSRs without contact)."""
        n = len(FSR_NAMES)
        inspector = scene_graph.model_inspector()
        self._index_of_geometry = fsr_geometries(plant, scene_graph, instance)
        self._body_index = [0] * n
        self._p_BF = [(0.0, 0.0, 0.0)] * n
        for body_name in (nao_model.LEFT_FOOT_BODY, nao_model.RIGHT_FOOT_BODY):
            body = plant.GetBodyByName(body_name, instance)
            for gid in plant.GetCollisionGeometriesForBody(body):
                k = self._index_of_geometry.get(gid)
                if k is None:
                    continue
                self._body_index[k] = int(body.index())
                p = inspector.GetPoseInFrame(gid).translation()
                self._p_BF[k] = (p[0], p[1], p[2] - nao_model.FSR_RADIUS)
        if len(self._index_of_geometry) != n:
            raise ValueError(
                f"found {len(self._index_of_geometry)} of {n} FSR geometries"
                " (a NAO added with sole='plate' needs FsrSensorsConfig.sole="
                "'plate')"
            )

    def _init_plate(self, plant, instance):
        """foot body index -> foot (0 left, 1 right), and each FSR's site on
        the sole plane in its foot's body frame (FSR_POSITIONS) [m]."""
        self._foot_bodies = [int(plant.GetBodyByName(b, instance).index()) for b in
                             (nao_model.LEFT_FOOT_BODY, nao_model.RIGHT_FOOT_BODY)]
        self._foot_of_body = {b: side for side, b in enumerate(self._foot_bodies)}
        xy = [nao_model.FSR_POSITIONS[k] for k in FSR_NAMES]
        self._quads = [xy[0:4], xy[4:8]]
        self._p_BF = [np.array([x, y, -nao_model.FOOT_HEIGHT]) for x, y in xy]

    @property
    def contact_results_input_port(self):
        """The ``contact_results`` input port."""
        return self._contact_port

    @property
    def fsr_contacts_input_port(self):
        """The optional ``fsr_contacts`` input port."""
        return self._fsr_contacts_port

    @property
    def body_poses_input_port(self):
        """The optional ``body_poses`` input port."""
        return self._poses_port

    @property
    def gains(self) -> list[float]:
        """The 8 sensor gains ``1 + gain error`` in use (incl. the random draw) [-]."""
        return list(self._gain)

    def _sphere_forces(self, context):
        """Each FSR sphere's normal force [N] and world contact position
        (x, y) [m], and whether that position is known (from the
        ``fsr_contacts`` input when it is connected, else from the contact
        results)."""
        n = len(FSR_NAMES)
        if self._fsr_contacts_port.HasValue(context):
            v = self._fsr_contacts_port.Eval(context).tolist()
            force, px, py = v[0:n], v[n:2 * n], v[2 * n:3 * n]
            located = [x != 0.0 for x in v[3 * n:4 * n]]
        else:
            force, px, py, located, _ = point_contact_loads(
                self._contact_port.Eval(context), self._index_of_geometry, {}, n, 0)

        # Positions of FSRs without contact, from the kinematics if available.
        if not all(located) and self._poses_port.HasValue(context):
            poses = self._poses_port.Eval(context)
            for k in range(n):
                if not located[k]:
                    p = poses[self._body_index[k]].multiply(np.array(self._p_BF[k]))
                    px[k], py[k] = p[0], p[1]
                    located[k] = True
        return force, px, py, located

    def _plate_forces(self, context):
        """The plate distribution of each foot's contact force over its FSRs
        [N], and the FSR sites' world (x, y) [m]."""
        if not self._poses_port.HasValue(context):
            raise ValueError("FsrSensorsConfig.sole='plate' needs the body_poses input"
                             " connected (plant.get_body_poses_output_port())")
        poses = self._poses_port.Eval(context)
        total, cop_W = fsr_models.foot_loads(self._contact_port.Eval(context),
                                             self._foot_of_body)
        n = len(FSR_NAMES)
        force, px, py = [0.0] * n, [0.0] * n, [0.0] * n
        for foot in (0, 1):
            X_WB = poses[self._foot_bodies[foot]]
            if total[foot] > 0.0:
                p_B = X_WB.inverse().multiply(cop_W[foot])
                shares = fsr_models.plate_weights(p_B[0:2], self._quads[foot])
                for j, w in enumerate(shares):
                    force[4 * foot + j] = w * total[foot]
            for k in range(4 * foot, 4 * foot + 4):
                p = X_WB.multiply(self._p_BF[k])
                px[k], py[k] = p[0], p[1]
        return force, px, py

    def _Update(self, context, discrete_state):
        cfg = self._config
        n = len(FSR_NAMES)
        if self._plate:
            force, px, py = self._plate_forces(context)
            located = [True] * n
        else:
            force, px, py, located = self._sphere_forces(context)

        # Sensor model.
        tick = int(context.get_discrete_state(self._tick_index).get_value()[0])
        if cfg.noise_std > 0.0:
            rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(
                (self._seed, tick))))  # default_rng((seed, tick)), without its dispatch
            noise = (cfg.noise_std * rng.standard_normal(n)).tolist()
        else:
            noise = [0.0] * n
        reading = [0.0] * n
        if self._play_index is not None:
            element = context.get_discrete_state(self._play_index).get_value().tolist()
        for k in range(n):
            f = force[k]
            if cfg.nonlinearity > 0.0:
                f = fsr_models.nonlinear(f, cfg.nonlinearity, cfg.full_scale)
            if self._play_index is not None:
                f = element[k] = fsr_models.play(element[k], f, self._width)
            r = self._gain[k] * f + self._bias[k] + noise[k]
            if cfg.quantization > 0.0:
                r = cfg.quantization * round(r / cfg.quantization)
            if cfg.clip_negative and r < 0.0:
                r = 0.0
            if r > cfg.max_force:
                r = cfg.max_force
            reading[k] = r
        if self._last_index is not None:
            last = context.get_discrete_state(self._last_index).get_value()
            reading = apply_faults(self._faults, context.get_time(), reading, last)
            discrete_state.set_value(self._last_index, reading)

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
        if self._ring_index is None:
            previous = [state(i).get_value()
                        for i in (self._cop_l_index, self._cop_r_index, self._zmp_index)]
        else:  # the undelayed CoPs of the previous tick, in the previous slot
            ring = state(self._ring_index).get_value()
            last = ((tick - 1) % self._latency) * _SLOT
            previous = [ring[last + j:last + j + 2] for j in (8, 10, 12)]
        cop_l = cop(left, previous[0])
        cop_r = cop(right, previous[1])
        zmp = cop(range(n), previous[2])
        feet = [sum(reading[0:4]), sum(reading[4:8])]
        if self._ring_index is not None:
            # Output the values of `latency` ticks ago, store this tick's.
            now = reading + list(cop_l) + list(cop_r) + list(zmp) + feet
            ring, old = fsr_models.ring_push(ring, tick, self._latency, now)
            discrete_state.set_value(self._ring_index, ring)
            reading, cop_l, cop_r = old[0:8], old[8:10], old[10:12]
            zmp, feet = old[12:14], old[14:16]
        if self._play_index is not None:
            discrete_state.set_value(self._play_index, element)
        discrete_state.set_value(self._fsr_index, reading)
        discrete_state.set_value(self._cop_l_index, list(cop_l))
        discrete_state.set_value(self._cop_r_index, list(cop_r))
        discrete_state.set_value(self._zmp_index, list(zmp))
        discrete_state.set_value(self._foot_index, feet)
        discrete_state.set_value(self._tick_index, [tick + 1.0])

