"""A load dropped onto the cart's deck as a free box (real contact and impact).

:func:`add_drop_load` adds the box and a collision box for the table top;
before its drop the box waits at rest on the floor (:func:`park_drop_load`),
and :func:`drop_load_onto_deck` moves it above the deck, moving with the cart.
"""

import numpy as np
from pydrake.geometry import Box, ProximityProperties, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import RigidBody
from pydrake.systems.framework import Context

from cartpush_drake.robots.cart import LOAD_RGBA, CartModel, load_box_inertia

#: Radius of the dropped box's four corner contact spheres [m].
DROP_SPHERE_RADIUS = 0.005
#: Where the dropped box waits, at rest on the floor, before its drop (world) [m].
DROP_PARKING = (-2.0, 2.0)


def add_drop_load(plant: MultibodyPlant, cart: CartModel, mass_kg: float) -> RigidBody:
    """Adds a free box of ``cart.config.load_size`` that can be dropped onto the
    deck (real contact and impact), and a collision box for the table top.

    The box touches through four spheres at its bottom corners (point contact
    on spheres is smooth); the table top's collision box is registered on the
    chassis. Call before ``Finalize``; place the box with :func:`park_drop_load`
    and drop it with :func:`drop_load_onto_deck`.

    Args:
        plant: an unfinalized MultibodyPlant holding the cart.
        cart: the cart.
        mass_kg: the box's mass [kg].
    """
    cfg = cart.config
    tx, ty, tz = cfg.table_size
    lx, ly, lz = cfg.load_size
    friction = ProximityProperties()
    friction.AddProperty("material", "coulomb_friction",
                         CoulombFriction(cfg.wheel_friction, cfg.wheel_friction))
    plant.RegisterCollisionGeometry(
        cart.chassis, RigidTransform([0, 0, cfg.table_height - tz / 2]), Box(tx, ty, tz),
        "table_top_collision", friction)
    inst = plant.AddModelInstance("dropped_load")
    box = plant.AddRigidBody("dropped_load", inst, load_box_inertia(mass_kg, cfg.load_size))
    r = DROP_SPHERE_RADIUS
    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
        p = [sx * (lx / 2 - r), sy * (ly / 2 - r), -lz / 2 + r]
        plant.RegisterCollisionGeometry(box, RigidTransform(p), Sphere(r),
                                        f"dropped_load_corner{i}", friction)
    plant.RegisterVisualGeometry(box, RigidTransform(), Box(lx, ly, lz), "dropped_load",
                                 LOAD_RGBA)
    return box


def park_drop_load(plant: MultibodyPlant, plant_context: Context, cart: CartModel,
                   box: RigidBody) -> None:
    """The box at rest on the floor at :data:`DROP_PARKING`, out of the way."""
    lz = cart.config.load_size[2]
    plant.SetFreeBodyPose(plant_context, box,
                          RigidTransform([*DROP_PARKING, lz / 2]))
    plant.SetFreeBodySpatialVelocity(plant_context, box, SpatialVelocity.Zero())


def drop_load_onto_deck(plant: MultibodyPlant, plant_context: Context, cart: CartModel,
                        box: RigidBody, height: float) -> None:
    """Moves the box above the deck's centre, its bottom ``height`` [m] above
    the table top, moving with the chassis; gravity does the rest."""
    cfg = cart.config
    X_WC = plant.EvalBodyPoseInWorld(plant_context, cart.chassis)
    lz = cfg.load_size[2]
    X_WB = X_WC @ RigidTransform([0.0, 0.0, cfg.table_height + height + lz / 2])
    plant.SetFreeBodyPose(plant_context, box, X_WB)
    V = plant.EvalBodySpatialVelocityInWorld(plant_context, cart.chassis)
    plant.SetFreeBodySpatialVelocity(
        plant_context, box, SpatialVelocity(np.zeros(3), V.translational()))



def exclude_robot_collisions(plant: MultibodyPlant, scene_graph, robot_instance,
                             cart: CartModel, box: RigidBody) -> None:
    """No contact between the robot and the table top or the box (the hands
    hold the handle behind the deck; only the cart and the floor carry the box)."""
    from pydrake.geometry import CollisionFilterDeclaration, GeometrySet

    robot = [g for b in plant.GetBodyIndices(robot_instance)
             for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))]
    other = (plant.GetCollisionGeometriesForBody(cart.chassis)
             + plant.GetCollisionGeometriesForBody(box))
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeBetween(GeometrySet(robot), GeometrySet(other)))
