"""The wheeled cart (a small table on four wheels), its load and its handle.

The cart is built in code from primitive shapes (no model file); every dimension and
mass is a field of :class:`CartConfig` and is listed in ``models/cart/README.md``.

Frames (monogram notation):

* ``C``, the chassis frame: origin on the floor plane, midway between the four wheel
  contact points; +x is the cart's rolling direction (forward, away from the robot),
  +z up. The chassis is a free body, so its pose ``X_WC`` is set with
  :func:`place_cart`.
* ``Hb``, ``handle_base``: a frame fixed on the chassis at
  ``(handle_offset_x, 0, handle_height)``, where the handle hangs.
* ``H``, the handle body frame: coincides with ``Hb`` when the three handle joints
  are at zero. The chain is chassis → ``handle_z`` (prismatic z) → ``handle_y``
  (prismatic y) → ``handle`` (revolute x, roll). The joints are undamped and are
  limited only far from zero, so only the push along x and a yaw (steering) couple
  reach the robot's hands.
* ``L``, the load body frame: at the centre of the load box, which sits on the table
  top; its mass and inertia are parameters of the plant context
  (:func:`set_load_mass`).

The floors are in :mod:`cartpush_drake.robots.floor`. Drag and handle effects
beyond C_rr (viscous drag, bearing torque, swivel casters, a sprung handle) are in
:mod:`cartpush_drake.robots.cart_realism`, all off by default.
"""


import dataclasses as dc

import numpy as np
from pydrake.geometry import Box, Cylinder
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    Frame,
    ModelInstanceIndex,
    PrismaticJoint,
    PrismaticSpring,
    RevoluteJoint,
    RigidBody,
    SpatialInertia,
    UnitInertia,
    WeldJoint,
)
from pydrake.systems.framework import Context

from cartpush_drake.robots.cart_realism import CartRealismConfig, add_handle_spring, add_wheel

#: Standard gravity used by the analytic checks [m/s²] (Drake's default).
GRAVITY = 9.81

#: Visual colours (RGBA).
_CHASSIS_RGBA = np.array([0.55, 0.35, 0.2, 1.0])
_HANDLE_RGBA = np.array([0.8, 0.1, 0.1, 1.0])
LOAD_RGBA = np.array([0.2, 0.4, 0.8, 0.8])

#: Wheel names, in the order used by :class:`CartModel` lists.
WHEEL_NAMES = ("wheel_front_left", "wheel_front_right", "wheel_rear_left",
               "wheel_rear_right")


@dc.dataclass
class CartConfig:
    """Geometry and masses of the cart (all loaded from YAML with plain types).

    Args:
        name: Model-instance name.
        chassis_mass: Mass of the chassis (table top, legs, handle post) [kg].
        wheel_mass: Mass of one wheel (solid cylinder) [kg].
        wheel_radius: Wheel radius r [m].
        wheel_width: Wheel width (visual, and the cylinder inertia) [m].
        wheelbase: Distance between front and rear axles, along chassis x [m].
        track: Distance between left and right wheel centres, along chassis y [m].
        table_size: Table-top box size (x, y, z) [m].
        table_height: Height of the table-top upper surface above the floor [m].
        handle_height: Height of the handle axis above the floor (NAO's hand height
            in the arms-forward stance) [m].
        handle_offset_x: Chassis-x position of the handle axis (negative: behind
            the chassis origin, towards the robot) [m].
        handle_width: Length of the handle bar along chassis y (visual) [m].
        handle_body_mass: Mass of each of the three handle bodies [kg].
        handle_travel_z: Half-range of the vertical handle slide (joint limit) [m].
        handle_travel_y: Half-range of the lateral handle slide (joint limit) [m].
        handle_roll_limit: Half-range of the handle roll joint [rad].
        load_size: Size of the load box (x, y, z) resting on the table [m].
        load_mass: Load mass at the start of a run [kg] (0 = no load).
        wheel_friction: Coulomb friction coefficient of the wheel surface (static =
            dynamic) [-]; Drake combines it with the floor's as 2ab/(a+b).
    """

    name: str = "cart"
    chassis_mass: float = 1.2  # [kg]
    wheel_mass: float = 0.05  # [kg]
    wheel_radius: float = 0.03  # [m]
    wheel_width: float = 0.02  # [m]
    wheelbase: float = 0.24  # [m]
    track: float = 0.20  # [m]
    table_size: list[float] = dc.field(default_factory=lambda: [0.32, 0.24, 0.015])
    table_height: float = 0.20  # [m]
    handle_height: float = 0.247  # [m]
    handle_offset_x: float = -0.20  # [m]
    handle_width: float = 0.24  # [m]
    handle_body_mass: float = 0.005  # [kg]
    handle_travel_z: float = 0.08  # [m]
    handle_travel_y: float = 0.10  # [m]
    handle_roll_limit: float = 0.6  # [rad]
    load_size: list[float] = dc.field(default_factory=lambda: [0.10, 0.10, 0.10])
    load_mass: float = 0.0  # [kg]
    wheel_friction: float = 1.0  # [-]

    def validate(self) -> None:
        """Raise ValueError on a cart that cannot be built."""
        if not (self.chassis_mass > 0 and self.load_mass >= 0):
            raise ValueError("cart.chassis_mass > 0 and cart.load_mass >= 0 needed")
        if not min(self.wheel_mass, self.wheel_radius, self.wheelbase, self.track) > 0:
            raise ValueError("cart: wheel_mass, wheel_radius, wheelbase, track > 0")

    @property
    def own_mass(self) -> float:
        """Mass of the cart without load: chassis, four wheels, handle [kg]."""
        return self.chassis_mass + 4 * self.wheel_mass + 3 * self.handle_body_mass

    @property
    def wheel_axial_inertia(self) -> float:
        """Moment of inertia of one wheel about its axle, m r²/2 [kg·m²]."""
        return 0.5 * self.wheel_mass * self.wheel_radius**2

    def effective_mass(self, load_mass: float) -> float:
        """Mass felt by a horizontal push on level ground [kg].

        Kinetic energy of the rolling cart is ½(m_cart + m_load)v² plus
        4·½·I_w·(v/r)², so m_eff = m_cart + m_load + 4·I_w/r² = m_cart + m_load +
        2·m_wheel for solid-cylinder wheels.
        """
        return (self.own_mass + load_mass
                + 4 * self.wheel_axial_inertia / self.wheel_radius**2)


@dc.dataclass
class CartModel:
    """Handles to the cart's multibody elements (valid after ``add_cart``).

    Attributes:
        config: The configuration the cart was built from.
        model_instance: The cart's model instance.
        chassis: The chassis (free) body, frame C.
        wheel_joints: The four wheel revolute joints (axis chassis y), in
            :data:`WHEEL_NAMES` order.
        wheel_bodies: The four wheel bodies, same order.
        wheel_radius: Wheel radius r [m].
        load: The load body (welded on the table top).
        handle: The handle body (last body of the z → y → roll chain).
        handle_frame: The handle body frame H.
        handle_base_frame: The frame Hb on the chassis where the handle hangs.
        handle_joints: The three handle joints (prismatic z, prismatic y,
            revolute x), chassis to handle.
        caster_joints: The swivel (revolute z) joints of the caster wheels, empty
            without casters; the caster wheels stay in ``wheel_joints`` (their
            spin joints, parent: the fork) and ``wheel_bodies``.
        realism: The drag and handle terms the cart was built with.
        handle_spring: The vertical handle spring, or None.
    """

    config: CartConfig
    model_instance: ModelInstanceIndex
    chassis: RigidBody
    wheel_joints: list[RevoluteJoint]
    wheel_bodies: list[RigidBody]
    wheel_radius: float
    load: RigidBody
    handle: RigidBody
    handle_frame: Frame
    handle_base_frame: Frame
    handle_joints: list
    caster_joints: list = dc.field(default_factory=list)
    realism: CartRealismConfig = dc.field(default_factory=CartRealismConfig)
    handle_spring: PrismaticSpring | None = None


def _box_inertia_about(mass: float, size, p_BoBcm) -> SpatialInertia:
    """Spatial inertia of a solid box of ``size`` centred at ``p_BoBcm``, about Bo."""
    G = UnitInertia.SolidBox(*size)
    return SpatialInertia.MakeFromCentralInertia(
        mass, np.asarray(p_BoBcm, dtype=float), G * mass)


def load_box_inertia(mass: float, size) -> SpatialInertia:
    """Solid-box spatial inertia of the load about its centre (zero for mass 0)."""
    if mass <= 0.0:
        return SpatialInertia.Zero()
    return SpatialInertia.SolidBoxWithMass(mass, *size)


def add_cart(plant: MultibodyPlant, config: CartConfig | None = None,
             realism: CartRealismConfig | None = None) -> CartModel:
    """Adds the cart (chassis, 4 wheels, load, 3-body handle) to an unfinalized plant.

    The wheels have Sphere collision geometry with Coulomb friction
    ``config.wheel_friction``; nothing else of the cart collides. The chassis
    inertia is that of the table-top box at ``table_height`` (legs and post are
    visual only and their mass is lumped into the top). On a plant without a
    SceneGraph (e.g. a kinematics-only plant) no geometry is registered.

    Args:
        plant: A discrete MultibodyPlant (SAP) that is not finalized yet.
        config: The cart geometry and masses; defaults to ``CartConfig()``.
        realism: Viscous wheel damping, swivel casters, the handle spring (the
            bearing torque goes to ``add_rolling_resistance`` through
            ``CartModel.realism``); defaults to ``CartRealismConfig()`` (all off).

    Returns:
        The :class:`CartModel` handles.
    """
    cfg = config or CartConfig()
    rc = realism or CartRealismConfig()
    rc.validate()
    inst = plant.AddModelInstance(cfg.name)
    has_geometry = plant.geometry_source_is_registered()

    def _vis(*args):  # (like the Parser, skip geometry without a SceneGraph)
        if has_geometry:
            plant.RegisterVisualGeometry(*args)

    def _col(*args):
        if has_geometry:
            plant.RegisterCollisionGeometry(*args)

    r = cfg.wheel_radius
    tx, ty, tz = cfg.table_size
    z_top_c = cfg.table_height - tz / 2  # table-top centre height [m]

    # Chassis: table top (+ lumped legs), free body (less the caster forks' mass).
    chassis = plant.AddRigidBody("chassis", inst, _box_inertia_about(
        rc.chassis_mass(cfg.chassis_mass), cfg.table_size, [0.0, 0.0, z_top_c]))
    _vis(chassis, RigidTransform([0, 0, z_top_c]), Box(tx, ty, tz), "table_top",
         _CHASSIS_RGBA)
    leg_h = z_top_c - tz / 2 - r
    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
        p = [sx * cfg.wheelbase / 2, sy * (cfg.track / 2 - 0.02), r + leg_h / 2]
        _vis(chassis, RigidTransform(p), Box(0.012, 0.012, leg_h), f"leg{i}",
             _CHASSIS_RGBA)
    # Handle posts from the table's rear edge up to the handle (visual only).
    x_h, z_h = cfg.handle_offset_x, cfg.handle_height
    for i, sy in enumerate((1, -1)):
        y = sy * cfg.handle_width / 2
        z0 = cfg.table_height - tz
        _vis(
            chassis, RigidTransform([(x_h - tx / 2) / 2, y, z0]),
            Box(abs(-tx / 2 - x_h), 0.01, 0.01), f"handle_arm{i}", _CHASSIS_RGBA)
        _vis(
            chassis, RigidTransform([x_h, y, (z0 + z_h) / 2]),
            Box(0.01, 0.01, abs(z_h - z0) + 0.01), f"handle_post{i}", _CHASSIS_RGBA)

    # Wheels on revolute joints about chassis y (cart_realism.add_wheel); the axle
    # away from the handle may hang on swivel casters.
    wheel_joints, wheel_bodies, caster_joints = [], [], []
    push_dir = -1 if x_h > 0.0 else 1  # casters on the axle away from the handle
    for name, (sx, sy) in zip(WHEEL_NAMES, ((1, 1), (1, -1), (-1, 1), (-1, -1)),
                              strict=True):
        joint, wheel, swivel = add_wheel(
            plant, inst, chassis, name, [sx * cfg.wheelbase / 2, sy * cfg.track / 2, r],
            cfg, rc, push_dir if rc.casters and sx == push_dir else 0, _vis, _col)
        wheel_joints.append(joint)
        wheel_bodies.append(wheel)
        caster_joints += [swivel] if swivel is not None else []

    # Load: welded on the table top; mass and inertia live in the context.
    lx, ly, lz = cfg.load_size
    load = plant.AddRigidBody("load", inst, load_box_inertia(cfg.load_mass,
                                                          cfg.load_size))
    plant.AddJoint(WeldJoint("load_weld", chassis.body_frame(), load.body_frame(),
                             RigidTransform([0.0, 0.0, cfg.table_height + lz / 2])))
    _vis(load, RigidTransform(), Box(lx, ly, lz), "load", LOAD_RGBA)

    # Handle: chassis -> prismatic z -> prismatic y -> revolute x -> handle.
    handle_base = plant.AddFrame(FixedOffsetFrame(
        "handle_base", chassis.body_frame(), RigidTransform([x_h, 0.0, z_h])))
    m_h = cfg.handle_body_mass
    small = SpatialInertia.SolidBoxWithMass(m_h, 0.02, cfg.handle_width, 0.02)
    parent = handle_base
    handle_joints = []
    chain = (
        ("handle_z", PrismaticJoint, [0.0, 0.0, 1.0], cfg.handle_travel_z),
        ("handle_y", PrismaticJoint, [0.0, 1.0, 0.0], cfg.handle_travel_y),
        ("handle", RevoluteJoint, [1.0, 0.0, 0.0], cfg.handle_roll_limit),
    )
    body = None
    for name, joint_type, axis, limit in chain:
        body = plant.AddRigidBody(name, inst, small)
        damping = rc.handle_vertical_damping if name == "handle_z" else 0.0
        joint = plant.AddJoint(joint_type(f"{name}_joint", parent, body.body_frame(),
                                          axis, -limit, limit, damping))
        handle_joints.append(joint)
        parent = body.body_frame()
    handle = body
    _vis(
        handle, RigidTransform(RotationMatrix.MakeXRotation(np.pi / 2)),
        Cylinder(0.008, cfg.handle_width), "handle_bar", _HANDLE_RGBA)

    spring = add_handle_spring(plant, handle_joints[0], rc, 3 * m_h)
    return CartModel(
        config=cfg, model_instance=inst, chassis=chassis, wheel_joints=wheel_joints,
        wheel_bodies=wheel_bodies, wheel_radius=r, load=load, handle=handle,
        handle_frame=handle.body_frame(), handle_base_frame=handle_base,
        handle_joints=handle_joints, caster_joints=caster_joints, realism=rc,
        handle_spring=spring)


def place_cart(plant: MultibodyPlant, plant_context: Context, cart: CartModel,
               X_WC: RigidTransform) -> None:
    """Sets the chassis pose X_WC and zeroes the wheel and handle joints and speeds.

    Caster swivels get their default (initial) angle and zero rate.
    """
    plant.SetFreeBodyPose(plant_context, cart.chassis, X_WC)
    plant.SetFreeBodySpatialVelocity(plant_context, cart.chassis,
                                     SpatialVelocity.Zero())
    for joint in cart.wheel_joints + cart.handle_joints:
        if isinstance(joint, PrismaticJoint):
            joint.set_translation(plant_context, 0.0)
            joint.set_translation_rate(plant_context, 0.0)
        else:
            joint.set_angle(plant_context, 0.0)
            joint.set_angular_rate(plant_context, 0.0)
    for joint in cart.caster_joints:
        joint.set_angle(plant_context, joint.get_default_angle())
        joint.set_angular_rate(plant_context, 0.0)


def set_load_mass(plant: MultibodyPlant, plant_context: Context, cart: CartModel,
                  mass_kg: float) -> None:
    """Sets the load's mass (solid box of ``load_size``) in the plant context.

    Uses ``RigidBody.SetSpatialInertiaInBodyFrame``; it takes effect at the next
    plant step, so it can be called between two ``AdvanceTo`` calls mid-run
    (``tests/robots/test_cart.py`` adds a load mid-run).
    ``RigidBody.SetMass`` also takes effect mid-run, but it only rescales the
    stored unit inertia: from the 0 kg start it leaves the load a point mass
    (rotational inertia 0), so it is not used.

    Args:
        plant: The finalized plant.
        plant_context: The plant's context (e.g. ``plant.GetMyMutableContextFromRoot``).
        cart: The cart handles.
        mass_kg: New load mass [kg], ≥ 0.
    """
    if mass_kg < 0.0:
        raise ValueError(f"load mass must be >= 0, got {mass_kg}")
    cart.load.SetSpatialInertiaInBodyFrame(
        plant_context, load_box_inertia(mass_kg, cart.config.load_size))


def cart_mass(plant: MultibodyPlant, plant_context: Context, cart: CartModel) -> float:
    """Total mass of the cart model instance in this context (incl. load) [kg]."""
    return sum(b.get_mass(plant_context)
               for b in (plant.get_body(i)
                         for i in plant.GetBodyIndices(cart.model_instance)))


def attach_hands(plant: MultibodyPlant, nao_instance: ModelInstanceIndex,
                 cart: CartModel, p_WP_list, X_WC: RigidTransform | None = None,
                 *args, hand_frame_names=("l_gripper", "r_gripper")) -> list:
    """Couples the robot's hands to the handle with one ball constraint per hand.

    The constraint points are given at the configuration where the coupling is to
    be exact (robot at its standing pose, cart at ``X_WC`` with handle joints at
    zero): each hand point P (the origin of a hand frame) is tied to the point of
    the handle body that coincides with it there. A ball constraint passes no
    moment, and the handle's z/y/roll joints pass no vertical force (unless
    sprung, ``CartRealismConfig``), no lateral force and no roll moment, so only
    the push along x and a yaw couple reach the robot.

    Two call forms are accepted:

    * ``attach_hands(plant, nao_instance, cart, p_WP_list, X_WC,
      hand_frame_names=("l_gripper", "r_gripper"))`` (preferred);
    * ``attach_hands(plant, cart, hand_bodies, p_BP_list, p_WP_list, X_WC)``
      (the first version's form: explicit bodies and body-frame points), kept
      for existing callers.

    Args:
        plant: An unfinalized SAP plant that already holds the robot and the cart.
        nao_instance: The robot's model instance.
        cart: The cart handles.
        p_WP_list: World positions of the hand frames' origins at the coupling
            configuration, one per frame in ``hand_frame_names`` [m].
        X_WC: The chassis pose at the coupling configuration.
        hand_frame_names: The robot's hand frames (default NAO's effector frames
            ``l_gripper`` / ``r_gripper``; any frame, e.g. a FixedOffsetFrame).

    Returns:
        The constraint ids, one per hand.
    """
    if isinstance(nao_instance, CartModel):  # legacy form, see above
        cart_model, hand_bodies, p_BP_list, p_WP = (nao_instance, cart, p_WP_list,
                                                    X_WC)
        (X_WC_legacy,) = args
        points = [(b, np.asarray(p, dtype=float), q) for b, p, q
                  in zip(hand_bodies, p_BP_list, p_WP, strict=True)]
        return _add_hand_constraints(plant, cart_model, points, X_WC_legacy)
    if args or X_WC is None:
        raise TypeError("attach_hands(plant, nao_instance, cart, p_WP_list, X_WC)")
    points = []
    for name, p_WP in zip(hand_frame_names, p_WP_list, strict=True):
        frame = plant.GetFrameByName(name, nao_instance)
        points.append((frame.body(), frame.GetFixedPoseInBodyFrame().translation(),
                       p_WP))
    return _add_hand_constraints(plant, cart, points, X_WC)


def _add_hand_constraints(plant, cart, points, X_WC) -> list:
    """One ball constraint per (hand body, p_BP, p_WP) onto the handle."""
    X_WH = X_WC @ cart.handle_base_frame.GetFixedPoseInBodyFrame()
    ids = []
    for body, p_BP, p_WP in points:
        p_HQ = X_WH.inverse() @ np.asarray(p_WP, dtype=float)
        ids.append(plant.AddBallConstraint(body, p_BP, cart.handle, p_HQ))
    return ids

