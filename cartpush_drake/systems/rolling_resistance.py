"""Rolling resistance of the cart's wheels, as wheel-joint torques.

Drake's contact model has no rolling friction (and no joint dry friction in 1.51), so
each wheel joint k receives

.. math::  τ_k = −(C_{rr} · N_k · r + τ_b) · \\tanh(ω_k / ω_ε)

[N·m], with N_k the wheel's contact normal force [N], r the wheel radius [m], ω_k the
wheel's joint rate [rad/s], ω_ε a regularisation rate [rad/s] and τ_b a
load-independent bearing torque per wheel [N·m] (0 by default; see
:class:`cartpush_drake.robots.cart_realism.CartRealismConfig`). At speed the cart
then feels F = C_rr·ΣN + 4·τ_b/r = C_rr·(m_cart + m_load)·g + 4·τ_b/r on level
ground.

Three further terms, all off by default (then the law above is computed exactly as
written), make the drag more than C_rr·N:

.. math::  τ_k = −\\big(a_k (1 + r|ω_k|/v_{ref}) + τ_b\\big)
           \\big(1 + b\\,e^{−|ω_k|/ω_b}\\big) \\tanh(ω_k / ω_ε),
           \\qquad a_k = C_{rr} (N_k/N_{ref})^α N_k r

a coefficient growing with the wheel load (α, ``load_exponent``; N_ref the empty
cart's mean wheel load), with the rolling speed (v_ref, ``speed_reference``; it
scales the load term a_k, not τ_b) and a breakaway of the whole amplitude near rest
(b, ω_b: ``breakaway``, ``breakaway_omega``). The sizes and their sources are with
``CartRealismConfig``.

Two ways of evaluating it are offered (``RollingResistanceConfig.mode``):

* ``"per_step"`` (default): the Python :class:`RollingResistance` system only
  refreshes the amplitudes a_k + τ_b from the contact results every
  ``period`` (10 ms, discrete state); the ω terms (the tanh, and the speed and
  breakaway factors when they are on) are evaluated at every plant step by
  C++ primitives (``MatrixGain`` → ``Mux`` → ``SymbolicVectorSystem`` →
  ``MatrixGain``) from the held a_k and the plant's current ω_k.
* ``"held"``: the whole torque is computed at the 10 ms tick from the ω of that
  instant and held (zero-order hold). Cheapest, but the drag near zero speed is a
  stiff explicit damper (time constant m·ω_ε·r/(C_rr·m·g) ≈ 2 ms for ω_ε = 0.05
  rad/s) sampled at 10 ms, so it chatters.

``per_step`` is the default: as accurate as ``held`` at speed, smooth near zero
speed, and no more expensive (``benchmarks/RESULTS.md``, component measurements).
"""


import dataclasses as dc

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.symbolic import Expression, Variable, exp, tanh
from pydrake.symbolic import abs as sym_abs
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import MatrixGain, Multiplexer, SymbolicVectorSystem

from cartpush_drake.robots.floor import FloorPatch, c_rr_at
from cartpush_drake.systems.contact_forces import point_contact_loads, wheel_geometries


@dc.dataclass
class RollingResistanceConfig:
    """Parameters of the rolling-resistance torque.

    Args:
        c_rr: Rolling-resistance coefficient C_rr [-] (usually
            ``FloorConfig.c_rr()``).
        omega_eps: Regularisation rate ω_ε of the tanh [rad/s].
        period: Refresh period of the normal forces (and, in ``held`` mode, of the
            torque) [s].
        mode: ``"per_step"`` (tanh at every plant step, in C++) or ``"held"``
            (torque held for ``period``); scene builders such as
            ``show_models.build_standing_scene`` also accept ``"none"`` (no
            resistance), which :func:`add_rolling_resistance` itself refuses.
        bearing_torque: τ_b, load-independent friction torque per wheel [N·m],
            added to the amplitude C_rr·N_k·r. :func:`add_rolling_resistance`
            also takes it from the cart's ``CartRealismConfig.bearing_torque``
            (set it in one of the two places; both non-zero is an error), and
            so the four terms below.
        load_exponent: α of the coefficient C_rr·(N_k/N_ref)^α [-] (0: C_rr).
        load_reference: N_ref [N], > 0 with α > 0; 0 lets
            :func:`add_rolling_resistance` use the empty cart's mean wheel load
            m_cart·abs(g_z)/4.
        speed_reference: v_ref of the speed factor 1 + r|ω|/v_ref on the load
            term [m/s] (0: none).
        breakaway: b of the breakaway factor 1 + b·exp(−|ω|/ω_b) [-] (0: none).
        breakaway_omega: ω_b of the breakaway factor [rad/s].
        patches: floor rectangles with a C_rr of their own
            (:class:`~cartpush_drake.robots.floor.FloorPatch`, the plant's
            coefficients): a wheel whose contact point is on one takes its
            C_rr in place of ``c_rr`` (the last listed wins).
    """

    c_rr: float = 0.07  # [-]
    omega_eps: float = 0.05  # [rad/s]
    period: float = 0.01  # [s]
    mode: str = "per_step"
    bearing_torque: float = 0.0  # [N·m] per wheel
    load_exponent: float = 0.0  # [-]
    load_reference: float = 0.0  # [N]
    speed_reference: float = 0.0  # [m/s]
    breakaway: float = 0.0  # [-]
    breakaway_omega: float = 0.2  # [rad/s]
    patches: list[FloorPatch] = dc.field(default_factory=list)

    def validate(self) -> None:
        """Raise ValueError on a law that cannot be evaluated."""
        if not (self.c_rr >= 0.0 and self.omega_eps > 0.0 and self.bearing_torque >= 0.0):
            raise ValueError("rolling resistance: c_rr >= 0, omega_eps > 0 and "
                             "bearing_torque >= 0 needed")
        if not (0.0 <= self.load_exponent <= 1.0
                and (self.load_exponent == 0.0 or self.load_reference > 0.0)):
            raise ValueError("rolling resistance: load_exponent in [0, 1], with "
                             f"load_reference > 0, got {self.load_exponent}, "
                             f"{self.load_reference}")
        if not (self.speed_reference >= 0.0 and self.breakaway >= 0.0
                and self.breakaway_omega > 0.0):
            raise ValueError("rolling resistance: speed_reference >= 0, breakaway >= 0 "
                             "and breakaway_omega > 0 needed")


#: The law's terms that :func:`add_rolling_resistance` takes from the cart's
#: ``CartRealismConfig`` (same field names in both dataclasses).
REALISM_TERMS = ("bearing_torque", "load_exponent", "speed_reference", "breakaway",
                 "breakaway_omega")


def law_factor(config: RollingResistanceConfig, r: float, a, omega):
    """The ω-dependent amplitude (a + (a − τ_b)·r|ω|/v_ref)·(1 + b·exp(−|ω|/ω_b))
    [N·m] of the held amplitude ``a`` = a_k + τ_b at the wheel rate ``omega``
    [rad/s], for numbers, arrays or symbolic Expressions; ``a`` itself when the
    speed and breakaway terms are off."""
    c = config
    w = sym_abs(omega) if isinstance(omega, (Expression, Variable)) else np.abs(omega)
    amp = a
    if c.speed_reference > 0.0:
        amp = amp + (a - c.bearing_torque) * (r / c.speed_reference) * w
    if c.breakaway > 0.0:
        e = exp(-w / c.breakaway_omega) if isinstance(w, Expression) else np.exp(
            -w / c.breakaway_omega)
        amp = amp * (1.0 + c.breakaway * e)
    return amp


class RollingResistance(LeafSystem):
    """Wheel normal forces (and the held rolling-resistance torque) at 10 ms.

    .. pydrake_system::

        name: RollingResistance
        input_ports:
        - contact_results
        - plant_state
        - wheel_normal_forces (optional)
        output_ports:
        - torque_amplitude
        - wheel_normal_forces
        - wheel_c_rr
        - generalized_force

    Ports:
        contact_results: the plant's ``ContactResults`` (abstract).
        plant_state: the plant's full state [q; v] (read at the tick for ``held``).
        wheel_normal_forces: optional, in place of ``contact_results``: the
            wheels' normal contact forces of a
            :class:`~cartpush_drake.systems.contact_forces.ContactForces` that
            also serves the FSRs (one pass over the contacts; the same values).
        torque_amplitude: a_k + τ_b = C_rr·(N_k/N_ref)^α·N_k·r + τ_b for the
            wheels [N·m] (held; before the speed and breakaway factors); with
            floor patches C_rr is each wheel's, at its contact point.
        wheel_c_rr: the C_rr each wheel felt at the last tick [-] (held; the
            config's ``c_rr`` for a wheel off every patch or without contact).
        wheel_normal_forces: N_k, the normal contact force of each wheel [N] (held).
        generalized_force: τ with τ[v_k] = the law's τ_k (module docstring) at
            the wheel joints' velocity indices, zero elsewhere [N·m], computed at
            the tick and held.

    Before the first plant step the contact results are empty, so N is 0 for the
    first ``period``.
    """

    def __init__(self, plant: MultibodyPlant, wheel_bodies, wheel_joints,
                 wheel_radius: float, config: RollingResistanceConfig):
        super().__init__()
        config.validate()
        self._config = config
        self._r = float(wheel_radius)
        self._nq = plant.num_positions()
        self._nv = plant.num_velocities()
        self._wheel_of_geometry = wheel_geometries(plant, wheel_bodies)
        self._v_index = np.array([j.velocity_start() for j in wheel_joints])
        self._nw = len(wheel_joints)
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self._state_port = self.DeclareVectorInputPort(
            "plant_state", plant.num_multibody_states())
        self._normal_forces_port = self.DeclareVectorInputPort(
            "wheel_normal_forces", self._nw)
        self._N_index = self.DeclareDiscreteState(self._nw)
        self._c_index = self.DeclareDiscreteState(np.full(self._nw, float(config.c_rr)))
        self._tau_index = self.DeclareDiscreteState(self._nv)
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=config.period, offset_sec=0.0, update=self._Update)
        self.torque_amplitude_port = self.DeclareVectorOutputPort(
            "torque_amplitude", BasicVector(self._nw), self._CalcAmplitude,
            {self.discrete_state_ticket(self._N_index),
             self.discrete_state_ticket(self._c_index)})
        self.wheel_normal_forces_port = self.DeclareStateOutputPort(
            "wheel_normal_forces", self._N_index)
        self.wheel_c_rr_port = self.DeclareStateOutputPort("wheel_c_rr", self._c_index)
        self.generalized_force_port = self.DeclareStateOutputPort(
            "generalized_force", self._tau_index)

    @property
    def wheel_velocity_indices(self) -> np.ndarray:
        """Indices of the wheel joint rates in the plant's velocity vector."""
        return self._v_index

    def _amplitude(self, N: np.ndarray, c_rr) -> np.ndarray:
        """a_k = C_rr,k·N_k·r, times (N_k/N_ref)^α when α is not 0 (+ τ_b when it
        is not 0) [N·m]."""
        c = self._config
        a = c_rr * self._r * N
        if c.load_exponent:
            a = a * (np.maximum(N, 0.0) / c.load_reference) ** c.load_exponent
        return a + c.bearing_torque if c.bearing_torque else a

    def _CalcAmplitude(self, context, output):
        N = context.get_discrete_state(self._N_index).get_value()
        c_rr = context.get_discrete_state(self._c_index).get_value()
        output.SetFromVector(self._amplitude(N, c_rr))

    def _wheel_c_rr(self, results) -> np.ndarray:
        """Each wheel's C_rr at its contact point (the first contact of its
        geometry; ``c_rr`` without contact)."""
        c = np.full(self._nw, float(self._config.c_rr))
        seen = [False] * self._nw
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            pair = info.point_pair()
            w = self._wheel_of_geometry.get(pair.id_A)
            if w is None:
                w = self._wheel_of_geometry.get(pair.id_B)
            if w is None or seen[w]:
                continue
            p = info.contact_point()
            c[w] = c_rr_at(self._config.patches, self._config.c_rr, p[0], p[1])
            seen[w] = True
        return c

    def _Update(self, context, discrete_state):
        if self._normal_forces_port.HasValue(context):
            N = self._normal_forces_port.Eval(context)
        else:
            N = np.array(point_contact_loads(self._contact_port.Eval(context), {},
                                             self._wheel_of_geometry, 0, self._nw)[4])
        discrete_state.set_value(self._N_index, N)
        c_rr = np.full(self._nw, float(self._config.c_rr))
        if self._config.patches:
            c_rr = self._wheel_c_rr(self._contact_port.Eval(context))
            discrete_state.set_value(self._c_index, c_rr)
        if self._config.mode == "held":
            w = self._state_port.Eval(context)[self._nq + self._v_index]
            tau = np.zeros(self._nv)
            tau[self._v_index] = (-law_factor(self._config, self._r, self._amplitude(N, c_rr), w)
                                  * np.tanh(w / self._config.omega_eps))
            discrete_state.set_value(self._tau_index, tau)


def add_rolling_resistance(builder: DiagramBuilder, plant: MultibodyPlant, cart,
                           config: RollingResistanceConfig, *,
                           connect: bool = True, normal_forces=None):
    """Adds the rolling-resistance torque of the cart's wheels to a diagram.

    Args:
        builder: The builder holding the (finalized) plant.
        plant: The plant.
        cart: The :class:`cartpush_drake.robots.cart.CartModel`; the terms
            :data:`REALISM_TERMS` of its ``realism`` that are not at their
            defaults (τ_b, α, v_ref, b, ω_b) are used.
        config: Coefficient, regularisation, period, mode and the terms; a
            ``load_reference`` of 0 becomes the empty cart's mean wheel load
            ``cart.config.own_mass``·abs(g_z)/4 (g from the finalized plant).
        connect: Connect the torque to the plant's applied generalized force
            input (set False to sum it with other generalized forces yourself).
        normal_forces: an output port of the wheels' normal forces (a
            :class:`~cartpush_drake.systems.contact_forces.ContactForces`'
            ``wheel_normal_forces``) to read instead of the contact results.

    Returns:
        ``(rr, tau_port)``: the :class:`RollingResistance` system and the output port
        carrying the full generalized-force vector (size nv) [N·m].
    """
    realism = getattr(cart, "realism", None)
    default = RollingResistanceConfig()
    for name in REALISM_TERMS if realism is not None else ():
        value, given = getattr(realism, name), getattr(config, name)
        if value == getattr(type(realism)(), name):
            continue
        if given != getattr(default, name) and given != value:
            raise ValueError(f"{name.replace('_', ' ')} given by both the cart's realism "
                             f"({value}) and the rolling-resistance config ({given})")
        config = dc.replace(config, **{name: value})
    if config.load_exponent and not config.load_reference:
        g_z = abs(float(plant.gravity_field().gravity_vector()[2]))
        config = dc.replace(config, load_reference=cart.config.own_mass * g_z / 4.0)
    rr = builder.AddSystem(RollingResistance(
        plant, cart.wheel_bodies, cart.wheel_joints, cart.wheel_radius, config))
    rr.set_name("rolling_resistance")
    if normal_forces is None or config.patches:  # the patches: the contact points
        builder.Connect(plant.get_contact_results_output_port(),
                        rr.GetInputPort("contact_results"))
    if normal_forces is not None:
        builder.Connect(normal_forces, rr.GetInputPort("wheel_normal_forces"))
    builder.Connect(plant.get_state_output_port(), rr.GetInputPort("plant_state"))
    if config.mode == "held":
        tau_port = rr.GetOutputPort("generalized_force")
    elif config.mode == "per_step":
        nw = len(cart.wheel_joints)
        nq, nv = plant.num_positions(), plant.num_velocities()
        vi = rr.wheel_velocity_indices
        select = np.zeros((nw, nq + nv))
        select[np.arange(nw), nq + vi] = 1.0 / config.omega_eps
        scaled_w = builder.AddSystem(MatrixGain(select))
        scaled_w.set_name("rolling_resistance_omega")
        mux = builder.AddSystem(Multiplexer([nw, nw]))
        mux.set_name("rolling_resistance_mux")
        u = [Variable(f"w{k}") for k in range(nw)]
        a = [Variable(f"a{k}") for k in range(nw)]
        r, eps = float(cart.wheel_radius), config.omega_eps
        law = builder.AddSystem(SymbolicVectorSystem(
            input=np.array(u + a),
            output=np.array([-law_factor(config, r, a[k], eps * u[k]) * tanh(u[k])
                             if config.speed_reference or config.breakaway
                             else -a[k] * tanh(u[k]) for k in range(nw)])))
        law.set_name("rolling_resistance_tanh")
        embed = np.zeros((nv, nw))
        embed[vi, np.arange(nw)] = 1.0
        to_tau = builder.AddSystem(MatrixGain(embed))
        to_tau.set_name("rolling_resistance_embed")
        builder.Connect(plant.get_state_output_port(), scaled_w.get_input_port())
        builder.Connect(scaled_w.get_output_port(), mux.get_input_port(0))
        builder.Connect(rr.GetOutputPort("torque_amplitude"), mux.get_input_port(1))
        builder.Connect(mux.get_output_port(), law.get_input_port())
        builder.Connect(law.get_output_port(), to_tau.get_input_port())
        tau_port = to_tau.get_output_port()
    else:
        raise ValueError(f"unknown rolling-resistance mode {config.mode!r}")
    if connect:
        builder.Connect(tau_port, plant.get_applied_generalized_force_input_port())
    return rr, tau_port
