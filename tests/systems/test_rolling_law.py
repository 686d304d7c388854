"""The wheels' drag law beyond C_rr·N (rolling_resistance with the cart's
realism): the load, speed and breakaway terms, each against the hand-computed
torque at given wheel loads N and rates ω in the built C++ chain, and that with
every term off the law is today's −C_rr·N·r·tanh(ω/ω_ε)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    ExternallyAppliedSpatialForce,
    MultibodyPlantConfig,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource

from cartpush_drake.robots.cart import CartConfig, add_cart, place_cart
from cartpush_drake.robots.cart_realism import CartRealismConfig
from cartpush_drake.robots.floor import FloorConfig, add_floor
from cartpush_drake.systems.rolling_resistance import (
    RollingResistanceConfig,
    add_rolling_resistance,
    law_factor,
)

G = 9.81
M = 1.415  # the empty cart [kg]
R = 0.03  # wheel radius [m]
EPS = 0.05  # ω_ε [rad/s]
N_REF = M * G / 4  # the empty cart's mean wheel load [N]
#: Wheel loads [N] and rates [rad/s] at which the law is evaluated (both signs,
#: near rest and rolling).
N_GIVEN = np.array([2.0, 3.47, 9.0, 16.0])
W_GIVEN = np.array([0.03, -0.15, 1.0, -4.0])


def _cart(builder, realism: CartRealismConfig | None, rr: RollingResistanceConfig):
    """A cart on the flat floor (SAP, 2 ms) with its rolling resistance."""
    plant, _ = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=2e-3, contact_model="point",
                             discrete_contact_approximation="lagged"), builder)
    add_floor(plant, FloorConfig())
    cart = add_cart(plant, CartConfig(), realism or CartRealismConfig())
    plant.Finalize()
    rr_sys, tau_port = add_rolling_resistance(builder, plant, cart, rr)
    return plant, cart, rr_sys, tau_port


def law_torques(realism: CartRealismConfig | None, N=N_GIVEN, omega=W_GIVEN,
                rr: RollingResistanceConfig | None = None):
    """The wheel torques [N·m] that the built per-step chain applies with the
    held wheel loads set to ``N`` and the wheel joints turning at ``omega``,
    and the amplitude port's value."""
    builder = DiagramBuilder()
    plant, cart, rr_sys, _ = _cart(builder, realism, rr or RollingResistanceConfig(c_rr=0.07))
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    for joint, w in zip(cart.wheel_joints, omega, strict=True):
        joint.set_angular_rate(pc, float(w))
    rr_ctx = rr_sys.GetMyMutableContextFromRoot(ctx)
    rr_ctx.SetDiscreteState(0, np.asarray(N, dtype=float))  # the held N_k
    tau = plant.get_applied_generalized_force_input_port().Eval(pc)
    amp = rr_sys.GetOutputPort("torque_amplitude").Eval(rr_ctx)
    return tau[rr_sys.wheel_velocity_indices], amp


def test_off_by_default_is_todays_law():
    """Defaults (and the realistic terms set to 0): the amplitude is exactly
    C_rr·N·r, the torque −C_rr·N·r·tanh(ω/ω_ε) to 1e-15 N·m, and the C++ law
    evaluates −a_k·tanh(u_k) bit for bit (u_k = ω_k/ω_ε)."""
    tau, amp = law_torques(None)
    assert np.array_equal(amp, 0.07 * R * N_GIVEN)
    np.testing.assert_allclose(tau, -0.07 * R * N_GIVEN * np.tanh(W_GIVEN / EPS),
                               rtol=0, atol=1e-15)
    zeroed = CartRealismConfig(c_rr_spread=0.3, load_exponent=0.0, speed_reference=0.0,
                               breakaway=0.0, breakaway_omega=0.7)
    tau2, amp2 = law_torques(zeroed)
    assert np.array_equal(tau2, tau) and np.array_equal(amp2, amp)
    builder = DiagramBuilder()
    _cart(builder, None, RollingResistanceConfig())
    law = builder.GetSubsystemByName("rolling_resistance_tanh")
    builder.Build()
    ctx = law.CreateDefaultContext()
    for k in range(4):
        x = np.zeros(8)
        x[k], x[4 + k] = 0.7, 0.3
        law.get_input_port().FixValue(ctx, x)
        assert law.get_output_port().Eval(ctx)[k] == -0.3 * math.tanh(0.7)


def test_load_term():
    """α = 1/3 (the N^(4/3) law): τ = −C_rr·(N/N_ref)^α·N·r·tanh(ω/ω_ε) with
    N_ref = m_cart·g/4 = 3.470 N, so a wheel at N_ref keeps C_rr·N·r; the
    amplitude port reads C_rr·(N/N_ref)^α·N·r."""
    tau, amp = law_torques(CartRealismConfig(load_exponent=1 / 3))
    assert N_REF == pytest.approx(3.470, abs=1e-3)
    a = 0.07 * R * N_GIVEN * (N_GIVEN / N_REF) ** (1 / 3)
    np.testing.assert_allclose(amp, a, rtol=1e-12)
    np.testing.assert_allclose(tau, -a * np.tanh(W_GIVEN / EPS), rtol=1e-12)
    # 16 N (a loaded wheel): 1.663 times the coefficient
    assert amp[3] / (0.07 * R * 16.0) == pytest.approx(1.6635, abs=1e-3)


def test_speed_term():
    """v_ref = 0.5 m/s: τ = −C_rr·N·r·(1 + r|ω|/v_ref)·tanh(ω/ω_ε) (at 4 rad/s,
    0.12 m/s: +24 %); τ_b = 1e-3 N·m is not scaled by it."""
    tau, amp = law_torques(CartRealismConfig(speed_reference=0.5))
    a = 0.07 * R * N_GIVEN
    np.testing.assert_allclose(amp, a, rtol=1e-12)
    speed = 1 + R * np.abs(W_GIVEN) / 0.5
    assert speed[3] == pytest.approx(1.24)
    np.testing.assert_allclose(tau, -a * speed * np.tanh(W_GIVEN / EPS), rtol=1e-12)
    tau_b, _ = law_torques(CartRealismConfig(speed_reference=0.5, bearing_torque=1e-3))
    np.testing.assert_allclose(tau_b, -(a * speed + 1e-3) * np.tanh(W_GIVEN / EPS),
                               rtol=1e-12)


def test_breakaway_term():
    """b = 0.5, ω_b = 0.2 rad/s: τ = −(C_rr·N·r + τ_b)·(1 + b·exp(−|ω|/ω_b))·
    tanh(ω/ω_ε), τ_b included (at 0.03 rad/s the factor is 1.430, at 4 rad/s
    1 + 1e-9)."""
    tau, _ = law_torques(CartRealismConfig(breakaway=0.5, breakaway_omega=0.2,
                                           bearing_torque=1e-3))
    factor = 1 + 0.5 * np.exp(-np.abs(W_GIVEN) / 0.2)
    assert factor[0] == pytest.approx(1.4304, abs=1e-4)
    np.testing.assert_allclose(
        tau, -(0.07 * R * N_GIVEN + 1e-3) * factor * np.tanh(W_GIVEN / EPS), rtol=1e-12)


def test_all_terms_together_and_held_mode():
    """The realistic() law (α = 0.1, v_ref = 1 m/s, b = 0.5, ω_b = 0.2 rad/s,
    τ_b = 5e-4 N·m): τ = −(a (1 + r|ω|/v_ref) + τ_b)(1 + b e^(−|ω|/ω_b))
    tanh(ω/ω_ε), a = C_rr (N/N_ref)^α N r; the ``held`` mode's factor
    (:func:`law_factor` on numbers) is the same to 1e-15."""
    rc = CartRealismConfig.realistic()
    tau, amp = law_torques(rc)
    a = 0.07 * R * N_GIVEN * (N_GIVEN / N_REF) ** 0.1
    np.testing.assert_allclose(amp, a + 5e-4, rtol=1e-12)
    expected = (-(a * (1 + R * np.abs(W_GIVEN) / 1.0) + 5e-4)
                * (1 + 0.5 * np.exp(-np.abs(W_GIVEN) / 0.2)) * np.tanh(W_GIVEN / EPS))
    np.testing.assert_allclose(tau, expected, rtol=1e-12)
    cfg = RollingResistanceConfig(bearing_torque=5e-4, load_exponent=0.1,
                                  load_reference=N_REF, speed_reference=1.0,
                                  breakaway=0.5, breakaway_omega=0.2)
    np.testing.assert_allclose(-law_factor(cfg, R, a + 5e-4, W_GIVEN)
                               * np.tanh(W_GIVEN / EPS), expected, rtol=0, atol=1e-15)


def test_terms_given_twice_and_bad_values_are_refused():
    """A term set both in the cart's realism and (differently) in the
    rolling-resistance config is an error naming it; so is α > 0 without a
    load reference, or a negative v_ref."""
    with pytest.raises(ValueError, match="load exponent given by both"):
        law_torques(CartRealismConfig(load_exponent=0.2),
                    rr=RollingResistanceConfig(load_exponent=0.3))
    with pytest.raises(ValueError, match="load_exponent"):
        RollingResistanceConfig(load_exponent=0.2).validate()
    with pytest.raises(ValueError, match="speed_reference"):
        RollingResistanceConfig(speed_reference=-1.0).validate()
    # the same value in both places is accepted
    tau, _ = law_torques(CartRealismConfig(breakaway=0.5),
                         rr=RollingResistanceConfig(c_rr=0.07, breakaway=0.5))
    assert tau[0] == pytest.approx(
        -0.07 * R * 2.0 * (1 + 0.5 * math.exp(-0.15)) * math.tanh(0.6), rel=1e-12)


def _creep_speed(push: float, realism: CartRealismConfig, t_end: float = 1.5):
    """Mean speed [m/s] over the last 0.5 s of the cart pushed at its chassis
    along +x with ``push`` newtons from rest."""
    builder = DiagramBuilder()
    plant, cart, _, _ = _cart(builder, realism, RollingResistanceConfig(c_rr=0.07))
    force = ExternallyAppliedSpatialForce()
    force.body_index = cart.chassis.index()
    force.p_BoBq_B = np.array([0.0, 0.0, 0.1])
    force.F_Bq_W = SpatialForce(np.zeros(3), [push, 0.0, 0.0])
    src = builder.AddSystem(ConstantValueSource(AbstractValue.Make([force])))
    builder.Connect(src.get_output_port(), plant.get_applied_spatial_force_input_port())
    sim = Simulator(builder.Build())
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    place_cart(plant, pc, cart, RigidTransform())
    x = []
    for k in range(int(round(t_end / 0.01))):
        sim.AdvanceTo(0.01 * (k + 1))
        x.append(plant.EvalBodyPoseInWorld(pc, cart.chassis).translation()[0])
    return (x[-1] - x[-51]) / 0.5


def test_breakaway_holds_a_push_between_rolling_and_static_drag():
    """b = 1, ω_b = 0.2 rad/s: a 1.2 N push, above the rolling drag C_rr m g =
    0.972 N and below the breakaway peak (1.55 × 0.972 N), leaves the cart
    creeping at the rate where (1 + b e^(−ω/ω_b)) tanh(ω/ω_ε) = 1.2/0.972
    (ω* = 0.0416 rad/s, v = r ω* = 1.25 mm/s) within 5 %; without the
    breakaway the same push accelerates it to > 0.1 m/s after 1.5 s."""
    w = np.linspace(1e-4, 0.1, 100001)
    f = (1 + 1.0 * np.exp(-w / 0.2)) * np.tanh(w / EPS)
    assert f.max() == pytest.approx(1.55, abs=0.01)
    w_star = w[np.argmax(f >= 1.2 / (0.07 * M * G))]
    assert w_star == pytest.approx(0.0416, abs=5e-4)
    v = _creep_speed(1.2, CartRealismConfig(breakaway=1.0, breakaway_omega=0.2))
    assert v == pytest.approx(R * w_star, rel=0.05)
    assert _creep_speed(1.2, CartRealismConfig()) > 0.1
