"""The cart's drag and handle terms beyond C_rr (cart_realism): viscous drag,
bearing torque, swivel casters, the sprung handle and the floor's drawn C_rr,
each against its analytic result on a cart alone (SAP, 2 ms); and that with the
defaults nothing changes. The drag law's load, speed and breakaway terms:
``tests/systems/test_rolling_law.py``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.common.yaml import yaml_load_typed
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce, SpatialVelocity
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    ExternallyAppliedSpatialForce,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PdControllerGains,
    PrismaticJoint,
    SpatialInertia,
    WeldJoint,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource

from cartpush_drake.robots.cart import CartConfig, add_cart, cart_mass, place_cart
from cartpush_drake.robots.cart_realism import (
    CartRealismConfig,
    floor_c_rr,
    handle_spring_force,
    plant_c_rr,
)
from cartpush_drake.robots.floor import FloorConfig, add_floor
from cartpush_drake.systems.rolling_resistance import (
    RollingResistanceConfig,
    add_rolling_resistance,
)

G = 9.81
M = 1.415  # cart mass [kg]
M_EFF = 1.515  # with the wheels' rotational inertia [kg]
R = 0.03  # wheel radius [m]
HAND_Y = 0.109  # hand points on the handle, ± along its bar [m]


class Rig:
    """A cart alone on the flat floor: pushed along world +x at the chassis,
    coasting from ``v0``, and/or with its handle held by a body welded to the
    world ``hold_dz`` above the coupling height (two ball constraints at
    y = ±0.109 m, like the hands)."""

    def __init__(self, realism: CartRealismConfig | None = None, *, push: float = 0.0,
                 c_rr: float = 0.07, v0: float = 0.0, hold_dz: float | None = None,
                 rr: RollingResistanceConfig | None = None):
        builder = DiagramBuilder()
        self.plant, _ = AddMultibodyPlant(
            MultibodyPlantConfig(time_step=2e-3, contact_model="point",
                                 discrete_contact_approximation="lagged"), builder)
        add_floor(self.plant, FloorConfig(rolling_coefficient=c_rr))
        self.cart = (add_cart(self.plant, CartConfig()) if realism is None
                     else add_cart(self.plant, CartConfig(), realism))
        self.holder_weld = None
        if hold_dz is not None:
            holder = self.plant.AddRigidBody(
                "holder", self.plant.AddModelInstance("holder"),
                SpatialInertia.SolidBoxWithMass(1e-3, 0.01, 0.01, 0.01))
            p_WH = self.cart.handle_base_frame.GetFixedPoseInBodyFrame().translation()
            self.holder_weld = self.plant.AddJoint(WeldJoint(
                "holder_weld", self.plant.world_frame(), holder.body_frame(),
                RigidTransform(p_WH + [0.0, 0.0, hold_dz])))
            for y in (HAND_Y, -HAND_Y):
                self.plant.AddBallConstraint(holder, [0, y, 0], self.cart.handle,
                                             [0, y, 0])
        self.plant.Finalize()
        self.rr, _ = add_rolling_resistance(
            builder, self.plant, self.cart, rr or RollingResistanceConfig(c_rr=c_rr))
        force = ExternallyAppliedSpatialForce()
        force.body_index = self.cart.chassis.index()
        force.p_BoBq_B = np.array([0.0, 0.0, 0.1])
        force.F_Bq_W = SpatialForce(np.zeros(3), [push, 0.0, 0.0])
        src = builder.AddSystem(ConstantValueSource(AbstractValue.Make([force])))
        builder.Connect(src.get_output_port(),
                        self.plant.get_applied_spatial_force_input_port())
        self.sim = Simulator(builder.Build())
        self.ctx = self.sim.get_mutable_context()
        self.pc = self.plant.GetMyMutableContextFromRoot(self.ctx)
        place_cart(self.plant, self.pc, self.cart, RigidTransform())
        if v0:
            self.plant.SetFreeBodySpatialVelocity(
                self.pc, self.cart.chassis, SpatialVelocity(np.zeros(3), [v0, 0, 0]))
            for joint in self.cart.wheel_joints:
                joint.set_angular_rate(self.pc, v0 / R)
        self.sim.Initialize()
        self.t, self.v, self.swivel = [], [], []

    def advance(self, t_end: float, dt: float = 0.01) -> None:
        """Advances to t_end, logging speed along x and swivel angles every dt."""
        t = self.ctx.get_time()
        while t < t_end - 1e-9:
            t = min(t + dt, t_end)
            self.sim.AdvanceTo(t)
            V = self.plant.EvalBodySpatialVelocityInWorld(self.pc, self.cart.chassis)
            self.t.append(t)
            self.v.append(float(V.translational()[0]))
            self.swivel.append([j.get_angle(self.pc) for j in self.cart.caster_joints])

    def window(self, t0: float, t1: float):
        """Mask of the log samples in (t0, t1]."""
        t = np.array(self.t)
        return (t > t0) & (t <= t1)

    def state(self) -> np.ndarray:
        """The plant's state [q; v]."""
        return self.plant.GetPositionsAndVelocities(self.pc).copy()


def test_defaults_are_off_and_load_from_yaml():
    """CartRealismConfig() is inactive and valid; it loads from YAML; realistic()
    is active and valid; impossible values are refused."""
    assert not CartRealismConfig().active
    CartRealismConfig().validate()
    cfg = yaml_load_typed(schema=CartRealismConfig,
                          data="{viscous_drag: 0.1, casters: true, handle_preload: 2.0,"
                               " handle_vertical_stiffness: 200.0}")
    assert cfg.casters and cfg.viscous_drag == 0.1 and cfg.active
    CartRealismConfig.realistic().validate()
    assert CartRealismConfig.realistic().active
    off = CartRealismConfig()
    assert (off.c_rr_spread, off.load_exponent, off.speed_reference, off.breakaway) == (
        0.0, 0.0, 0.0, 0.0)
    for bad in (dict(viscous_drag=-1.0), dict(casters=True, caster_trail=0.0),
                dict(casters=True, caster_fork_mass=0.0),
                dict(handle_preload=2.0), dict(c_rr_spread=1.0), dict(c_rr_spread=-0.1),
                dict(load_exponent=-0.1), dict(speed_reference=-1.0),
                dict(breakaway=-0.5), dict(breakaway_omega=0.0)):
        with pytest.raises(ValueError):
            CartRealismConfig(**bad).validate()


def test_casters_off_changes_nothing():
    """With the defaults, or with casters off but caster fields set, the plant
    and a 0.5 s push at 1.5 N are bit-identical to ``add_cart(plant, cfg)``."""
    runs = [Rig(None, push=1.5), Rig(CartRealismConfig(), push=1.5),
            Rig(CartRealismConfig(caster_trail=0.02, caster_initial_angle_deg=30.0,
                                  caster_damping=5e-3), push=1.5)]
    for run in runs:
        run.advance(0.5)
        assert run.cart.caster_joints == [] and run.cart.handle_spring is None
    base = runs[0].state()
    for run in runs[1:]:
        assert run.plant.num_positions() == runs[0].plant.num_positions()
        assert run.state().tobytes() == base.tobytes()
        assert run.v == runs[0].v


def test_viscous_drag_terminal_speed():
    """c_v = 5 N·s/m (damping c_v r²/4 = 1.125e-3 N·m·s/rad per wheel), F = 1.5 N,
    C_rr = 0.07: terminal speed (F − C_rr m g)/c_v = 0.1057 m/s within 2 %
    (time constant m_eff/c_v = 0.30 s, measured over 2.0–2.5 s)."""
    run = Rig(CartRealismConfig(viscous_drag=5.0), push=1.5)
    for joint in run.cart.wheel_joints:
        assert joint.default_damping() == pytest.approx(5.0 * R**2 / 4, rel=1e-12)
    run.advance(2.5)
    v_t = (1.5 - 0.07 * M * G) / 5.0
    assert v_t == pytest.approx(0.1057, abs=1e-4)
    v = np.mean(np.array(run.v)[run.window(2.0, 2.5)])
    assert v == pytest.approx(v_t, rel=0.02)
    # Without the viscous term the cart would still accelerate at 0.35 m/s².
    assert abs(np.polyfit(np.array(run.t)[run.window(2.0, 2.5)],
                          np.array(run.v)[run.window(2.0, 2.5)], 1)[0]) < 0.01


def test_bearing_torque_coasting_deceleration():
    """C_rr = 0, τ_b = 5e-3 N·m per wheel: the cart coasting from 0.5 m/s
    decelerates at 4 τ_b/(r m_eff) = 0.440 m/s² within 2 % (fit over 0.1–0.8 s),
    and the amplitude port reads τ_b on each wheel."""
    run = Rig(CartRealismConfig(bearing_torque=5e-3), c_rr=0.0, v0=0.5)
    run.advance(0.8)
    t, v = np.array(run.t), np.array(run.v)
    m = run.window(0.1, 0.8)
    a = np.polyfit(t[m], v[m], 1)[0]
    pred = -4 * 5e-3 / (R * M_EFF)
    assert pred == pytest.approx(-0.440, abs=1e-3)
    assert a == pytest.approx(pred, rel=0.02)
    amp = run.rr.GetOutputPort("torque_amplitude").Eval(
        run.rr.GetMyContextFromRoot(run.ctx))
    np.testing.assert_allclose(amp, 5e-3, rtol=1e-12)


def test_bearing_torque_adds_to_rolling_resistance():
    """With C_rr = 0.07 and τ_b = 2e-3 N·m the amplitude is C_rr·N·r + τ_b;
    given in the rolling-resistance config instead it acts the same; given in
    both (different) it is refused."""
    rc = CartRealismConfig(bearing_torque=2e-3)
    run = Rig(rc, push=1.5)
    run.advance(0.2)
    rr_ctx = run.rr.GetMyContextFromRoot(run.ctx)
    N = run.rr.GetOutputPort("wheel_normal_forces").Eval(rr_ctx)
    np.testing.assert_allclose(run.rr.GetOutputPort("torque_amplitude").Eval(rr_ctx),
                               0.07 * N * R + 2e-3, rtol=1e-12)
    other = Rig(None, push=1.5, rr=RollingResistanceConfig(bearing_torque=2e-3))
    other.advance(0.2)
    assert other.state().tobytes() == run.state().tobytes()
    with pytest.raises(ValueError, match="bearing torque"):
        Rig(rc, rr=RollingResistanceConfig(bearing_torque=1e-3))


def test_casters_swing_into_line():
    """Front casters (trail 15 mm) started 30° out of line; a 1.5 N push along +x
    aligns both within 2° after 1 s (the cart has rolled ~0.17 m, >10 trails).

    The cart's mass is unchanged (the forks come out of the chassis), the caster
    wheels keep their rolling resistance (4 wheel joints, 4 amplitudes), and the
    wheels at the handle end stay fixed.
    """
    rc = CartRealismConfig(casters=True, caster_initial_angle_deg=30.0)
    run = Rig(rc, push=1.5)
    cart = run.cart
    assert [j.name() for j in cart.caster_joints] == [
        "wheel_front_left_swivel", "wheel_front_right_swivel"]
    assert cart_mass(run.plant, run.pc, cart) == pytest.approx(M, abs=1e-12)
    assert len(cart.wheel_joints) == 4
    assert cart.wheel_joints[0].parent_body().name() == "wheel_front_left_fork"
    assert cart.wheel_joints[2].parent_body().name() == "chassis"
    run.advance(1.0)
    np.testing.assert_allclose(run.swivel[0], math.radians(30.0), atol=math.radians(5))
    assert max(abs(a) for a in run.swivel[-1]) < math.radians(2.0)
    amp = run.rr.GetOutputPort("torque_amplitude").Eval(
        run.rr.GetMyContextFromRoot(run.ctx))
    assert np.all(amp > 0.07 * R * 2.0)  # every wheel carries ≥ 2 N


@pytest.mark.parametrize("dz", [0.0, 0.005])
def test_handle_preload_and_stiffness(dz):
    """k = 200 N/m, P = 2 N, handle held dz above the coupling height for 1 s:
    the handle pushes up on the holder with P − k·dz (2 N, 1 N) within 1 %, the
    wheels carry m g + P − k·dz, and the reaction at handle_z_joint (spring and
    damper included) is that plus the chain's weight 3·5 g·g."""
    rc = CartRealismConfig(handle_vertical_stiffness=200.0, handle_preload=2.0,
                           handle_vertical_damping=2.0)
    run = Rig(rc, hold_dz=dz)
    assert run.cart.handle_spring.stiffness() == 200.0
    run.advance(1.0)
    up = 2.0 - 200.0 * dz
    reactions = run.plant.get_reaction_forces_output_port().Eval(run.pc)
    f_holder = reactions[int(run.holder_weld.index())].translational()
    # world on holder: the holder's weight up, the handle's push down
    assert -(f_holder[2] - 1e-3 * G) == pytest.approx(up, rel=0.01)
    N = run.rr.GetOutputPort("wheel_normal_forces").Eval(
        run.rr.GetMyContextFromRoot(run.ctx))
    assert np.sum(N) == pytest.approx(M * G + up, rel=0.01)
    chain = 3 * 0.005 * G
    f_z = reactions[int(run.cart.handle_joints[0].index())].translational()[2]
    assert f_z == pytest.approx(up + chain, rel=0.01)
    assert handle_spring_force(run.plant, run.pc, run.cart) == pytest.approx(
        up + chain, rel=0.01)


def _drag_at_speed(realism: CartRealismConfig, v: float, t_end: float,
                   normals: list | None = None) -> float:
    """Mean force [N] over the last 0.5 s that a pusher on a world prismatic x
    joint, held at speed ``v`` by an in-plant damper servo (SAP, implicit), needs
    to move the cart through its handle (two ball constraints, like the hands);
    the wheels' normal forces of that window are appended to ``normals``."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=2e-3, contact_model="point",
                             discrete_contact_approximation="lagged"), builder)
    add_floor(plant, FloorConfig())
    cart = add_cart(plant, CartConfig(), realism)
    inst = plant.AddModelInstance("pusher")
    pusher = plant.AddRigidBody("pusher", inst,
                                SpatialInertia.SolidBoxWithMass(0.05, 0.02, 0.3, 0.02))
    base = plant.AddFrame(FixedOffsetFrame("pusher_base", plant.world_frame(),
                                           cart.handle_base_frame.GetFixedPoseInBodyFrame()))
    joint = plant.AddJoint(PrismaticJoint("pusher_x", base, pusher.body_frame(), [1, 0, 0]))
    plant.AddJointActuator("pusher_servo", joint, 1e6).set_controller_gains(
        PdControllerGains(p=0.0, d=3e3))
    for y in (HAND_Y, -HAND_Y):
        plant.AddBallConstraint(pusher, [0, y, 0], cart.handle, [0, y, 0])
    plant.Finalize()
    rr, _ = add_rolling_resistance(builder, plant, cart, RollingResistanceConfig())
    for port, value in ((plant.get_desired_state_input_port(inst), [0.0, v]),
                        (plant.get_actuation_input_port(inst), [0.0])):
        builder.Connect(builder.AddSystem(ConstantVectorSource(value)).get_output_port(),
                        port)
    sim = Simulator(builder.Build())
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    place_cart(plant, pc, cart, RigidTransform())
    forces = []
    for k in range(int(round(t_end / 0.01))):
        sim.AdvanceTo(0.01 * (k + 1))
        if 0.01 * (k + 1) > t_end - 0.5:
            forces.append(plant.get_net_actuation_output_port(inst).Eval(pc)[0])
            if normals is not None:
                normals.append(rr.GetOutputPort("wheel_normal_forces").Eval(
                    rr.GetMyContextFromRoot(sim.get_context())).copy())
    return float(np.mean(forces))


def test_realistic_cart_fitted_mu():
    """The realistic() cart pushed through its handle at v = 0.03 m/s (casters
    from 30°, ω = v/r = 1 rad/s): the drag is, from the wheel loads N_k of the
    same window, Σ_k [C_rr N_k (N_k/N_ref)^0.1 (1 + v/1 m/s) + τ_b/r]
    (1 + 0.5 e^(−1/0.2)) + c_v v with N_ref = m g/4, within 1 %; with the
    wheels carrying m g + P (P = 2 N) that is 1.234 N, so a fitted μ = F/(m g)
    is 0.0889, not C_rr = 0.07 (the idealised cart gives C_rr (m g − m_chain g)
    = 0.9614 N: the hands hold the handle chain up)."""
    rc = CartRealismConfig.realistic()
    normals: list = []
    F = _drag_at_speed(rc, 0.03, 2.5, normals)
    N = np.mean(normals, axis=0)
    assert np.sum(N) == pytest.approx(M * G + 2.0, rel=0.01)
    N_ref, breakaway = M * G / 4, 1 + 0.5 * math.exp(-1.0 / 0.2)
    pred = float(np.sum(0.07 * N * (N / N_ref) ** 0.1 * (1 + 0.03 / 1.0) + 5e-4 / R)
                 * breakaway + 0.1 * 0.03)
    assert F == pytest.approx(pred, rel=0.01)
    assert pred == pytest.approx(1.234, abs=2e-3)
    assert F / (M * G) == pytest.approx(0.0889, abs=5e-4)
    ideal = _drag_at_speed(CartRealismConfig(), 0.03, 1.0)
    assert ideal == pytest.approx(0.07 * (M - 0.015) * G, rel=0.01)


class _Scenario:
    """The three sections :func:`plant_c_rr` reads, as a stand-in scenario."""

    def __init__(self, random_seed: int, floor_seed: int = -1, spread: float = 0.3,
                 c_rr: float = 0.07):
        self.random_seed = random_seed
        self.floor = FloorConfig(rolling_coefficient=c_rr)
        self.plant = type("Plant", (), {"floor_seed": floor_seed,
                                        "cart": CartRealismConfig(c_rr_spread=spread)})()


def test_floor_c_rr_drawn_per_floor_seed():
    """The floor's C_rr: the same floor seed gives the same value whatever the
    run's random_seed; floor_seed −1 uses random_seed; seeds 0..1999 all lie
    within 0.07·(1 ± 0.3), spread over it (extremes within 1 % of the bounds),
    with a mean of 0.07 within 4 standard errors (0.07·0.3/√3/√2000 = 2.7e-4);
    spread 0 returns the nominal itself."""
    a = plant_c_rr(_Scenario(random_seed=1, floor_seed=7))
    assert plant_c_rr(_Scenario(random_seed=2, floor_seed=7)) == a
    assert plant_c_rr(_Scenario(random_seed=7)) == a == floor_c_rr(0.07, 0.3, 7)
    assert plant_c_rr(_Scenario(random_seed=1, floor_seed=8)) != a
    draws = np.array([floor_c_rr(0.07, 0.3, k) for k in range(2000)])
    assert np.all(np.abs(draws - 0.07) <= 0.07 * 0.3)
    assert draws.min() < 0.07 * 0.71 and draws.max() > 0.07 * 1.29
    sem = 0.07 * 0.3 / math.sqrt(3) / math.sqrt(2000)
    assert sem == pytest.approx(2.7e-4, abs=1e-5)
    assert abs(draws.mean() - 0.07) < 4 * sem
    assert plant_c_rr(_Scenario(random_seed=3, spread=0.0, c_rr=0.15)) == 0.15
    with pytest.raises(ValueError, match="floor seed"):
        floor_c_rr(0.07, 0.3, -2)


def test_floor_c_rr_stream_is_its_own():
    """The draw is u·spread with u = Generator(PCG64(SeedSequence((seed, 1 << 43))))
    .uniform(−1, 1), a key no other draw of a run uses (the masses, backlash and
    FSR gain draws with the same seed give other numbers)."""
    for seed in (0, 1000):
        u = np.random.Generator(np.random.PCG64(np.random.SeedSequence(
            (seed, 1 << 43)))).uniform(-1.0, 1.0)
        assert floor_c_rr(0.07, 0.3, seed) == 0.07 * (1.0 + 0.3 * u)
        for key in (1 << 40, 1 << 41, 1 << 42, 1 << 44):
            assert np.random.default_rng((seed, key)).uniform(-1.0, 1.0) != u
