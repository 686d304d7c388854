"""Cart drag and handle effects beyond a single rolling coefficient (all off by default).

With :class:`CartRealismConfig` at its defaults the cart of
:func:`cartpush_drake.robots.cart.add_cart` is exactly the idealised one: the wheel
drag is C_rr·N (a Coulomb force proportional to the load), the wheels are fixed
on their axles and the handle passes no vertical force. Each term below adds a
physical effect that a fitted rolling coefficient μ has to absorb:

* **viscous drag** F = −c_v·v, as viscous damping d = c_v·r²/4 on each wheel
  joint (SAP treats joint damping implicitly, so it costs nothing per step);
* **bearing friction**, a load-independent torque τ_b·tanh(ω/ω_ε) per wheel,
  added to the amplitude of the rolling-resistance law
  (:mod:`cartpush_drake.systems.rolling_resistance`, evaluated per plant step in
  C++), so the cart feels 4·τ_b/r more drag whatever its load;
* **swivel casters** on the two wheels of the axle *away from the handle*
  (the front axle of the default cart): each hangs on a vertical revolute
  joint (``<wheel>_swivel``) through a fork, its axle trailing the swivel axis
  by ``caster_trail`` in the pushing direction; the wheels at the handle stay
  fixed. This is the layout of a shopping trolley pushed from its handle end:
  the fixed axle next to the hands keeps the push point close to the fixed
  axle (lever 0.08 m instead of 0.32 m for the jack-knife moment of a push
  from behind), the hands steer with the yaw couple, and a trailing caster is
  self-aligning when pushed. Started misaligned, the casters swing into line
  within a few trails of travel (distance ≈ trail·ln(θ0/θ)); in that
  transient the contact friction that turns them pushes the cart sideways and
  yaws it. Held by two hands (the handle's y slide passes no lateral force)
  this reaches the robot as a yaw couple (measured in ``benchmarks/RESULTS.md``);
* **a handle that carries vertical load**: a linear spring (Drake
  ``PrismaticSpring``) and damping on the handle's prismatic z joint;
* **a floor that is not the nominal one**: the plant's C_rr is the floor's
  nominal coefficient times (1 + u·``c_rr_spread``), u uniform in [−1, 1] drawn
  from the floor seed (:func:`floor_c_rr`, :func:`plant_c_rr`), while the
  robot is told the nominal value;
* **a drag law that is not C_rr·N alone** (evaluated by
  :mod:`cartpush_drake.systems.rolling_resistance`): a coefficient that grows
  with the wheel load, C_rr·(N/N_ref)^α (``load_exponent``; N_ref the empty
  cart's mean wheel load), with the rolling speed, (1 + r|ω|/v_ref)
  (``speed_reference``), and a breakaway near rest, the whole amplitude times
  (1 + b·exp(−|ω|/ω_b)) (``breakaway``, ``breakaway_omega``).

Sign convention of the handle: the spring pushes the handle chain *up*
(+z of the handle base frame Hb, chassis z) with k·(z0 − z) − c·ż, z the
``handle_z_joint`` translation. Its rest position z0 = (P + m_chain·g)/k is
chosen so that, held at the coupling configuration (handle joints at zero,
level ground, at rest), the handle pushes **up on the hands with P** =
``handle_preload`` newtons while the spring also carries the handle chain's
own weight m_chain·g (3 × 5 g). So the hands push down on the cart with P and
the wheels carry m_cart·g + P; the hands' upward force is P − k·dz when they
are dz above the coupling height. The reaction force that Drake reports at
``handle_z_joint`` is the whole force across that cut, spring and damper
included (checked in ``tests/robots/test_cart_realism.py``), so the chassis-side
ground truth of :mod:`cartpush_drake.systems.hand_force` stays complete;
:func:`handle_spring_force` gives the spring's and damper's share alone.
"""

import dataclasses as dc
import math

import numpy as np
from pydrake.geometry import Box, Cylinder, ProximityProperties, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PrismaticJoint,
    PrismaticSpring,
    RevoluteJoint,
    RigidBody,
    SpatialInertia,
)
from pydrake.systems.framework import Context

#: Visual colours (RGBA): wheel tyre, spoke (the chassis colour), caster fork.
_WHEEL_RGBA = np.array([0.1, 0.1, 0.1, 1.0])
_SPOKE_RGBA = np.array([0.55, 0.35, 0.2, 1.0])
_FORK_RGBA = np.array([0.6, 0.6, 0.6, 1.0])
#: Seed-sequence key of the floor's C_rr draw (the masses, backlash and FSR
#: gains use 1 << 41, 1 << 42, 1 << 40; the sensor noise the tick number).
_FLOOR_STREAM = 1 << 43


@dc.dataclass
class CartRealismConfig:
    """Drag and handle terms of the simulated cart (plain YAML types; all off).

    Args:
        viscous_drag: c_v, drag force per unit cart speed on level ground
            [N·s/m], applied as damping c_v·r²/4 [N·m·s/rad] on each of the four
            wheel joints. Published speed terms are small at walking speed:
            Gillespie (Fundamentals of Vehicle Dynamics) gives
            f_r = 0.01·(1 + V/160 km/h) for tyres, ≈ 0.003 N·s/m for this
            1.4 kg cart; Petroff's law for a greased journal (Shigley's
            Mechanical Engineering Design) gives ≈ 0.004 N·s/m with base-oil
            viscosity (0.09 Pa·s, 2 mm journal, 10 mm long, 50 µm gap);
            grease's apparent viscosity at these low shear rates is one to two
            orders higher. :meth:`realistic` assumes 0.1 (the upper end).
        bearing_torque: τ_b, load-independent friction torque per wheel axle
            [N·m], applied as −τ_b·tanh(ω/ω_ε). In the SKF bearing friction
            model (SKF Rolling bearings catalogue, "Friction":
            M = M_rr + M_sl + M_seal + M_drag) the load term of a lightly
            loaded miniature ball bearing is small (0.5·μ·P·d with μ ≈ 0.0015:
            2e-5 N·m for P = 3.5 N, d = 8 mm) and the load-independent seal and
            grease terms dominate. :meth:`realistic` assumes 5e-4 N·m (0.5 N·mm,
            a contact-sealed or greased toy wheel), i.e. 4·τ_b/r = 0.067 N.
        casters: Put the two wheels of the axle away from the handle on swivel
            casters (see the module docstring); False keeps four fixed wheels.
        caster_trail: Horizontal offset between the swivel axis and the wheel
            axle [m], > 0 (the axle trails the axis when the cart is pushed).
            Caster catalogues (Blickle, Tente: the "offset" column) list offsets
            of a fraction of the wheel diameter; 0.015 m (half the radius of
            this 60 mm wheel) is assumed.
        caster_damping: Viscous damping of each swivel joint [N·m·s/rad];
            assumed 1e-3 (a greased swivel race, standing in for its friction).
            It must stay below μ·N·trail/θ̇ ≈ 3.5 N·0.015 m/(10 rad/s) ≈ 5e-3,
            or the contact cannot turn the caster. With 2e-4 a cart pushed at
            its chassis from 30° overshoots to −7° and yaws 2.3° (1e-3: no
            overshoot, 0.5° yaw).
        caster_initial_angle_deg: Swivel angle of both casters about chassis +z
            at the start (set as the joints' default angle and by
            ``place_cart``) [deg]; 0 = aligned with the rolling direction.
        caster_fork_mass: Mass of each caster fork [kg], > 0 (assumed 5 g); it is
            taken out of ``CartConfig.chassis_mass``, so the cart's total mass
            stays ``CartConfig.own_mass``.
        handle_vertical_stiffness: k of the spring on the handle's prismatic z
            joint [N/m]; 0 = the joint is free and passes no vertical force.
            :meth:`realistic` assumes 200 N/m (a soft grip: the hands' vertical
            force changes by 0.2 N per mm of hand height).
        handle_preload: P, the upward force of the handle on the hands at the
            coupling configuration [N] (module docstring: sign convention); the
            share of the arms' weight resting on the handle. Each NAO arm
            weighs 0.579 kg (shoulder 0.093, bicep 0.158, elbow 0.065, forearm
            0.078, wrist and hand 0.185 kg, Aldebaran's NAO mass tables), 5.7 N;
            resting hands put a fraction of it on the handle. :meth:`realistic`
            assumes 2 N for both hands (18 % of the two arms' 11.4 N). Needs
            k > 0 when not 0.
        handle_vertical_damping: Viscous damping of the handle's z joint
            [N·s/m]; assumed 2 in :meth:`realistic`.
        c_rr_spread: The simulated floor's C_rr is the nominal one (the
            ``floor:`` section's, which the robot is told) times 1 + u·spread,
            u uniform in [−1, 1], drawn once per floor from
            ``PlantConfig.floor_seed`` (:func:`floor_c_rr`) [-], in [0, 1).
            :meth:`realistic` assumes 0.3: a floor of the kind the robot was
            told, within ±30 % of its nominal coefficient (0.049 to 0.091 for
            the nominal 0.07 of the flat floor).
        load_exponent: α of a coefficient that grows with the wheel's normal
            load N, C_rr·(N/N_ref)^α, i.e. a drag ∝ N^(1+α) [-], in [0, 1];
            N_ref is the empty cart's mean wheel load m_cart·g/4 (so the empty
            cart's coefficient is C_rr; the handle preload is load). A rigid
            wheel rolling into a deformable surface gives N^(4/3) (Bekker,
            Introduction to Terrain-Vehicle Systems, 1969: compaction
            resistance ∝ W^((2n+2)/(2n+1)), n = 1; Johnson, Contact
            Mechanics, 1985, ch. 9: the hysteresis loss of a sphere rolling
            on a viscoelastic surface, ∝ W^(4/3)), α = 1/3; the idealised
            C_rr·N is α = 0. A hard floor under a hard plastic tyre lies
            between; :meth:`realistic` assumes α = 0.1 (a 5 kg load: +16 % on
            each wheel's coefficient, 8 kg: +21 %; α = 1/3 would give +65 %
            and +88 %).
        speed_reference: v_ref of a rolling coefficient that grows with the
            wheel's rolling speed, C_rr·(1 + r|ω|/v_ref) [m/s] (0 = no speed
            term); it multiplies the load term, not τ_b. Gillespie's tyre
            formula f_r = 0.01·(1 + V/160 km/h) is this form with v_ref = 44
            m/s; the hysteresis loss of a viscoelastic tyre grows with the
            rolling speed up to the speed where the deformation time a/v
            matches the material's relaxation time (Hunter, J. Appl. Mech.
            28, 1961), far below 44 m/s for a 60 mm polymer wheel.
            :meth:`realistic` assumes 1 m/s (+2.7 % at the walk's 0.027 m/s).
        breakaway: b, the resisting torque amplitude (load term and τ_b) is
            raised near rest by the factor 1 + b·exp(−|ω|/ω_b) [-], >= 0
            (static above rolling friction, the exponential Stribeck form of
            Armstrong-Hélouvry, Dupont and Canudas de Wit, Automatica 30,
            1994). :meth:`realistic` assumes 0.5 (a starting resistance of 1.5
            times the rolling one).
        breakaway_omega: ω_b, the wheel rate over which the breakaway decays
            [rad/s], > 0; assumed 0.2 (a Stribeck speed of 6 mm/s at the tyre,
            above the tanh regularisation ω_ε = 0.05 rad/s so that the peak
            is resolved).
    """

    viscous_drag: float = 0.0  # [N·s/m]
    bearing_torque: float = 0.0  # [N·m] per wheel
    casters: bool = False
    caster_trail: float = 0.015  # [m]
    caster_damping: float = 1e-3  # [N·m·s/rad]
    caster_initial_angle_deg: float = 0.0  # [deg]
    caster_fork_mass: float = 0.005  # [kg]
    handle_vertical_stiffness: float = 0.0  # [N/m]
    handle_preload: float = 0.0  # [N]
    handle_vertical_damping: float = 0.0  # [N·s/m]
    c_rr_spread: float = 0.0  # [-]
    load_exponent: float = 0.0  # [-]
    speed_reference: float = 0.0  # [m/s], 0 = none
    breakaway: float = 0.0  # [-]
    breakaway_omega: float = 0.2  # [rad/s]

    @classmethod
    def realistic(cls) -> "CartRealismConfig":
        """The suggested sizes for the toy cart (1.4 kg, r = 0.03 m), all on.

        The casters start 30° out of line (the cart was last moved sideways).
        On a floor of C_rr = 0.07, pushed through the handle at a steady
        0.03 m/s (ω = 1 rad/s), the drag is Σ_k [C_rr N_k (N_k/N_ref)^0.1
        (1 + v/v_ref) + τ_b/r]·(1 + b e^(−ω/ω_b)) + c_v v = 1.234 N on the
        empty cart (the wheels carrying m g + P): a fitted μ = F/(m g) of
        0.089 (equal wheel loads: 0.086 with a 2 kg load, 0.088 with 5 kg,
        0.090 with 8 kg, the load term outgrowing the load-independent ones;
        the idealised cart:
        0.069 for all, the hands holding the 15 g handle chain up). The floor
        itself has C_rr within ±30 % of the nominal 0.07 the robot is told
        (:func:`plant_c_rr`).
        """
        return cls(viscous_drag=0.1, bearing_torque=5e-4, casters=True,
                   caster_trail=0.015, caster_damping=1e-3,
                   caster_initial_angle_deg=30.0, caster_fork_mass=0.005,
                   handle_vertical_stiffness=200.0, handle_preload=2.0,
                   handle_vertical_damping=2.0, c_rr_spread=0.3, load_exponent=0.1,
                   speed_reference=1.0, breakaway=0.5, breakaway_omega=0.2)

    @property
    def active(self) -> bool:
        """Whether any term differs from the idealised cart."""
        return (self.viscous_drag != 0.0 or self.bearing_torque != 0.0
                or self.casters or self.handle_vertical_stiffness != 0.0
                or self.handle_preload != 0.0 or self.handle_vertical_damping != 0.0
                or self.c_rr_spread != 0.0 or self.load_exponent != 0.0
                or self.speed_reference != 0.0 or self.breakaway != 0.0)

    def validate(self) -> None:
        """Raise ValueError on a value that cannot be simulated."""
        if min(self.viscous_drag, self.bearing_torque, self.caster_damping,
               self.caster_fork_mass, self.handle_vertical_stiffness,
               self.handle_vertical_damping) < 0.0:
            raise ValueError("cart realism: viscous_drag, bearing_torque, caster_damping, "
                             "caster_fork_mass, handle stiffness and damping must be >= 0")
        if self.casters and not (0.0 < self.caster_trail <= 0.1
                                 and self.caster_fork_mass > 0.0):
            raise ValueError("cart realism: casters need caster_trail in (0, 0.1] m and "
                             f"caster_fork_mass > 0, got {self.caster_trail}, "
                             f"{self.caster_fork_mass}")
        if self.handle_preload != 0.0 and self.handle_vertical_stiffness <= 0.0:
            raise ValueError("cart realism: handle_preload needs "
                             "handle_vertical_stiffness > 0")
        if not (0.0 <= self.c_rr_spread < 1.0 and 0.0 <= self.load_exponent <= 1.0):
            raise ValueError("cart realism: c_rr_spread must be in [0, 1) and load_exponent "
                             f"in [0, 1], got {self.c_rr_spread}, {self.load_exponent}")
        if not (self.speed_reference >= 0.0 and self.breakaway >= 0.0
                and self.breakaway_omega > 0.0):
            raise ValueError("cart realism: speed_reference >= 0, breakaway >= 0 and "
                             f"breakaway_omega > 0 needed, got {self.speed_reference}, "
                             f"{self.breakaway}, {self.breakaway_omega}")

    def wheel_damping(self, wheel_radius: float) -> float:
        """Damping per wheel joint that gives the cart c_v: c_v·r²/4 [N·m·s/rad]."""
        return self.viscous_drag * wheel_radius**2 / 4.0

    def chassis_mass(self, chassis_mass: float) -> float:
        """The chassis body's mass: ``chassis_mass`` less the two caster forks [kg]."""
        if not self.casters:
            return chassis_mass
        m = chassis_mass - 2.0 * self.caster_fork_mass
        if m <= 0.0:
            raise ValueError("cart: chassis_mass must exceed 2 caster_fork_mass")
        return m


def floor_c_rr(nominal: float, spread: float, floor_seed: int) -> float:
    """The simulated floor's rolling coefficient: ``nominal``·(1 + u·``spread``) [-].

    u is uniform in [−1, 1], drawn from ``numpy.random.SeedSequence((floor_seed,
    _FLOOR_STREAM))``, a stream of its own (no other draw of a run uses that
    key), so the same floor seed gives the same floor whatever else the run
    draws. ``spread`` 0 returns ``nominal`` itself.

    Args:
        nominal: The floor's nominal C_rr (``FloorConfig.c_rr()``) [-].
        spread: ``CartRealismConfig.c_rr_spread`` [-].
        floor_seed: The floor's seed, >= 0.
    """
    if spread == 0.0:
        return float(nominal)
    if int(floor_seed) < 0:
        raise ValueError(f"floor_c_rr: the floor seed must be >= 0, got {floor_seed}")
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(
        (int(floor_seed), _FLOOR_STREAM))))
    return float(nominal) * (1.0 + float(spread) * float(rng.uniform(-1.0, 1.0)))


def plant_c_rr(scenario) -> float:
    """The C_rr of the simulated floor of a multibody ``scenario`` (a
    :class:`~cartpush_drake.scenario.Scenario`) [-]: the
    floor's nominal coefficient drawn with ``plant.cart.c_rr_spread`` from
    ``plant.floor_seed`` (−1: the run's ``random_seed``), :func:`floor_c_rr`.
    The robot's side is told ``robot.mu`` and never sees this value."""
    plant = scenario.plant
    seed = scenario.random_seed if plant.floor_seed == -1 else plant.floor_seed
    return floor_c_rr(scenario.floor.c_rr(), plant.cart.c_rr_spread, seed)


def plant_patches(scenario) -> list:
    """The floor patches of the simulated floor of a multibody ``scenario``:
    ``floor.patches`` with each coefficient drawn like the floor's own, i.e.
    scaled by :func:`plant_c_rr` / ``floor.c_rr()`` (the same draw for the
    whole floor: a floor seed makes every surface of it rougher or smoother)."""
    nominal = scenario.floor.c_rr()
    scale = plant_c_rr(scenario) / nominal if nominal > 0 else 1.0
    return [dc.replace(p, rolling_coefficient=p.rolling_coefficient * scale)
            for p in scenario.floor.patches]


def add_wheel(plant: MultibodyPlant, instance, chassis, name: str, p_CA, cart_config,
              realism: CartRealismConfig, caster_dir: int, add_visual,
              add_collision) -> tuple[RevoluteJoint, RigidBody, RevoluteJoint | None]:
    """Adds one wheel on a revolute joint about its axle (chassis y at swivel 0).

    The wheel is a solid cylinder (``wheel_mass``, ``wheel_radius``,
    ``wheel_width``) with a ``Sphere(r)`` collision of Coulomb friction
    ``wheel_friction``, a cylinder visual and a spoke; its joint ``<name>_joint``
    has damping :meth:`CartRealismConfig.wheel_damping`. With ``caster_dir`` 0
    the axle frame ``<name>_axle`` is fixed on the chassis at ``p_CA``; with ±1
    it is on a caster fork (:func:`add_caster_swivel`).

    Args:
        plant: The unfinalized plant.
        instance: The cart's model instance.
        chassis: The chassis body C.
        name: The wheel's name.
        p_CA: The axle centre in C (at swivel angle 0) [m].
        cart_config: The :class:`cartpush_drake.robots.cart.CartConfig`.
        realism: The drag and caster terms.
        caster_dir: 0 (fixed wheel) or the pushing direction ±1 along x_C.
        add_visual: ``add_visual(body, X_BG, shape, name, rgba)`` or a no-op.
        add_collision: ``add_collision(body, X_BG, shape, name, props)`` or a no-op.

    Returns:
        ``(wheel_joint, wheel_body, swivel_joint or None)``.
    """
    c, r = cart_config, cart_config.wheel_radius
    wheel = plant.AddRigidBody(name, instance, SpatialInertia.SolidCylinderWithMass(
        c.wheel_mass, r, c.wheel_width, [0.0, 1.0, 0.0]))
    swivel = None
    if caster_dir:
        swivel, axle = add_caster_swivel(plant, instance, chassis, name, p_CA,
                                         caster_dir, realism, add_visual)
    else:
        axle = plant.AddFrame(FixedOffsetFrame(
            f"{name}_axle", chassis.body_frame(), RigidTransform(p_CA)))
    joint = plant.AddJoint(RevoluteJoint(
        f"{name}_joint", axle, wheel.body_frame(), [0.0, 1.0, 0.0],
        realism.wheel_damping(r)))
    props = ProximityProperties()
    props.AddProperty("material", "coulomb_friction",
                      CoulombFriction(c.wheel_friction, c.wheel_friction))
    add_collision(wheel, RigidTransform(), Sphere(r), f"{name}_collision", props)
    add_visual(
        wheel, RigidTransform(RotationMatrix.MakeXRotation(np.pi / 2)),
        Cylinder(r, c.wheel_width), f"{name}_visual", _WHEEL_RGBA)
    add_visual(  # a spoke, so that rotation is visible
        wheel, RigidTransform([0, math.copysign(1.0, p_CA[1]) * c.wheel_width * 0.55, 0]),
        Box(1.6 * r, 0.002, 0.006), f"{name}_spoke", _SPOKE_RGBA)
    return joint, wheel, swivel


def add_caster_swivel(plant: MultibodyPlant, instance, chassis, wheel_name: str,
                      p_CA, direction: float, realism: CartRealismConfig,
                      add_visual) -> tuple[RevoluteJoint, FixedOffsetFrame]:
    """Adds a caster fork on a vertical swivel joint, to carry one wheel.

    The swivel axis (chassis z) passes through ``p_CA + direction·trail·x̂_C``,
    so at swivel angle 0 the wheel axle is at ``p_CA`` (the fixed-wheel
    position: wheelbase and static wheel loads unchanged) and trails the axis
    when the cart moves along ``direction``·x_C.

    Args:
        plant: The unfinalized plant.
        instance: The cart's model instance.
        chassis: The chassis body C.
        wheel_name: The wheel's name (the joint is ``<wheel_name>_swivel``).
        p_CA: The wheel axle centre in C at swivel angle 0 [m].
        direction: +1 or −1, the pushing direction along chassis x.
        realism: Trail, damping, fork mass, initial angle.
        add_visual: ``add_visual(body, X_BG, shape, name, rgba)`` or a no-op.

    Returns:
        ``(swivel_joint, axle_frame)``: the revolute z joint and the fork frame
        on which the wheel's revolute joint hangs (axes aligned with the fork).
    """
    trail = direction * realism.caster_trail
    m = realism.caster_fork_mass
    fork = plant.AddRigidBody(f"{wheel_name}_fork", instance,
                              SpatialInertia.SolidBoxWithMass(m, abs(trail) + 0.01,
                                                              0.03, 0.02))
    pivot = plant.AddFrame(FixedOffsetFrame(
        f"{wheel_name}_pivot", chassis.body_frame(),
        RigidTransform(np.asarray(p_CA, dtype=float) + [trail, 0.0, 0.0])))
    swivel = plant.AddJoint(RevoluteJoint(
        f"{wheel_name}_swivel", pivot, fork.body_frame(), [0.0, 0.0, 1.0],
        realism.caster_damping))
    swivel.set_default_angle(math.radians(realism.caster_initial_angle_deg))
    axle = plant.AddFrame(FixedOffsetFrame(
        f"{wheel_name}_axle", fork.body_frame(), RigidTransform([-trail, 0.0, 0.0])))
    add_visual(fork, RigidTransform([-trail / 2, 0.0, 0.012]),
               Box(abs(trail) + 0.006, 0.026, 0.004), f"{wheel_name}_fork", _FORK_RGBA)
    return swivel, axle


def add_handle_spring(plant: MultibodyPlant, handle_z_joint: PrismaticJoint,
                      realism: CartRealismConfig,
                      chain_mass: float) -> PrismaticSpring | None:
    """Adds the vertical handle spring (None when ``handle_vertical_stiffness`` is 0).

    Rest position z0 = (P + m_chain·g)/k with g the plant's gravity magnitude at
    this call (module docstring: sign convention).

    Args:
        plant: The unfinalized plant.
        handle_z_joint: The handle's prismatic z joint (chassis → handle_z).
        realism: Stiffness k [N/m] and preload P [N].
        chain_mass: Mass of the bodies outboard of the joint [kg].
    """
    k = realism.handle_vertical_stiffness
    if k <= 0.0:
        return None
    g = float(np.linalg.norm(plant.gravity_field().gravity_vector()))
    z0 = (realism.handle_preload + chain_mass * g) / k
    return plant.AddForceElement(PrismaticSpring(handle_z_joint, z0, k))


def handle_spring_force(plant: MultibodyPlant, plant_context: Context, cart) -> float:
    """Upward force of the handle spring and damper on the handle chain [N].

    k·(z0 − z) − c·ż along the handle base's z axis, 0 without a spring or
    damping. Held at rest, the hands feel this minus the handle chain's weight.

    Args:
        plant: The finalized plant.
        plant_context: The plant's context.
        cart: The :class:`cartpush_drake.robots.cart.CartModel`.
    """
    joint = cart.handle_joints[0]
    z = joint.get_translation(plant_context)
    f = -joint.GetDampingVector(plant_context)[0] * joint.get_translation_rate(
        plant_context)
    if cart.handle_spring is not None:
        s = cart.handle_spring
        f += s.stiffness() * (s.nominal_position() - z)
    return float(f)
