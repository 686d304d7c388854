"""ContactCop: the true centre of pressure of the feet on the floor (evaluation only).

The judge of a run must not see what the robot sees: the FSR ZMP carries the
sensors' errors that the observer shares. This system reads the plant's
contact results (ground truth, never wired into estimation or control) and,
every ``period`` (10 ms, held in between), takes the point contacts between
the NAO's feet and the floor (the world body's collision geometry):

* the true centre of pressure ``cop = Σ_i f_i p_i / Σ_i f_i`` of their
  contact forces, f_i the force component along the floor's normal (world
  +z: on a uniform incline the world frame is the slope's frame) and p_i the
  contact points (x, y) [m];
* the contact polygon: the convex hull of the contact sites of every foot
  that touches the floor (a foot with a contact carrying more than
  ``min_point_force`` [N]): its four collision spheres, i.e. the FSR spheres
  when those are the soles' contacts, the plate's corners with
  ``sole: plate``, placed at the feet's true poses (from the plant's state,
  on a private kinematic context); and the
  CoP's signed ``margin`` to its nearest edge [m] (positive inside). The CoP
  of the contact forces cannot leave that polygon; it reaches its edge (a
  margin of 0) when the foot rests on an edge of its contacts, i.e. tips;
* ``normal_force``, the total normal force of those contacts [N].

Without a contact carrying ``min_point_force`` the outputs hold their last
values (margin −1 m before the first contact).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import LeafSystem

from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.nao import convex_hull

#: Margin output before the first contact [m].
NO_CONTACT_MARGIN = -1.0


def hull_margin(point, points: np.ndarray) -> float:
    """Signed distance of ``point`` (x, y) inside the convex hull of
    ``points`` (n, 2) [m]: positive inside (to the nearest edge), negative
    outside; a hull of fewer than three non-collinear points (a segment, a
    point) gives minus the distance to it.

    Plain floats on the few sites of two feet (the per-edge arithmetic of the
    vectorised form, operation for operation, so the same bits)."""
    px, py = (float(v) for v in np.asarray(point, dtype=float).reshape(2))
    unique = sorted(set(map(tuple, np.asarray(points, dtype=float).reshape(-1, 2).tolist())))
    if len(unique) > 2:
        hull = convex_hull(unique).tolist()
    else:
        hull = unique
    if len(hull) >= 3:
        inside = math.inf
        for (ax, ay), (bx, by) in zip(hull, hull[1:] + hull[:1], strict=True):
            ex, ey = bx - ax, by - ay
            length = math.sqrt(ex * ex + ey * ey)
            d = (px - ax) * (-ey / length) + (py - ay) * (ex / length)
            if d < inside or d != d:  # the smallest; a NaN stays, as in np.min
                inside = d
        if inside >= 0.0:
            return inside
        return -_distance_to_boundary(np.array([px, py]), np.array(hull))
    if len(hull) == 0:
        return NO_CONTACT_MARGIN
    return -_distance_to_boundary(np.array([px, py]), np.array(hull))


def _distance_to_boundary(p: np.ndarray, hull: np.ndarray) -> float:
    """Distance of ``p`` to the closed polyline of ``hull`` (1 or more points) [m]."""
    if len(hull) == 1:
        return float(np.linalg.norm(p - hull[0]))
    best = np.inf
    for a, b in zip(hull, np.roll(hull, -1, axis=0), strict=True):
        e = b - a
        L2 = float(e @ e)
        s = 0.0 if L2 == 0.0 else min(max(float((p - a) @ e) / L2, 0.0), 1.0)
        best = min(best, float(np.linalg.norm(p - (a + s * e))))
    return best


class ContactCop(LeafSystem):
    """True CoP of the feet's floor contacts and its margin in their contact polygon.

    .. pydrake_system::

        name: ContactCop
        input_ports:
        - contact_results
        - plant_state
        output_ports:
        - cop
        - margin
        - normal_force

    Ports:
        contact_results: ``plant.get_contact_results_output_port()``.
        plant_state: ``plant.get_state_output_port()`` (the whole plant's
            state: its positions pose the two feet).
        cop: world (x, y) of the true CoP [m].
        margin: signed distance of the CoP inside the contact polygon [m].
        normal_force: total normal force of the feet on the floor [N].

    Args:
        plant: the finalized plant.
        scene_graph: its SceneGraph.
        instance: the NAO model instance.
        period: update period [s].
        min_point_force: a contact point carrying less is not part of the
            contact polygon [N].
    """

    def __init__(self, plant: MultibodyPlant, scene_graph: SceneGraph,
                 instance: ModelInstanceIndex, period: float = 0.01,
                 min_point_force: float = 0.05):
        super().__init__()
        self._min_force = float(min_point_force)
        inspector = scene_graph.model_inspector()
        self._foot_of = {}  # geometry id -> foot (0 left, 1 right)
        self._foot_bodies, self._sites = [], []  # per foot: body, sites (n, 3) in B
        for foot, name in enumerate((nao_model.LEFT_FOOT_BODY, nao_model.RIGHT_FOOT_BODY)):
            body = plant.GetBodyByName(name, instance)
            gids = plant.GetCollisionGeometriesForBody(body)
            self._foot_of.update({g: foot for g in gids})
            self._foot_bodies.append(body)
            self._sites.append(np.array([inspector.GetPoseInFrame(g).translation()
                                         for g in gids]))
        self._feet = set(self._foot_of)
        self._floor = set(plant.GetCollisionGeometriesForBody(plant.world_body()))
        if not self._floor:
            raise ValueError("ContactCop: the world body has no collision geometry (a floor)")
        self.contact_results_input = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self._plant = plant
        self._kin = plant.CreateDefaultContext()  # scratch: the feet's poses
        self._nq = plant.num_positions()
        self.plant_state_input = self.DeclareVectorInputPort(
            "plant_state", plant.num_multibody_states())
        self._cop_index = self.DeclareDiscreteState(2)
        self._margin_index = self.DeclareDiscreteState(np.array([NO_CONTACT_MARGIN]))
        self._force_index = self.DeclareDiscreteState(1)
        self.cop_output = self.DeclareStateOutputPort("cop", self._cop_index)
        self.margin_output = self.DeclareStateOutputPort("margin", self._margin_index)
        self.normal_force_output = self.DeclareStateOutputPort("normal_force",
                                                               self._force_index)
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=period, offset_sec=0.0,
                                                update=self._Update)

    def _feet_contacts(self, results: ContactResults) -> tuple[list, list, list]:
        """:meth:`contacts` as lists: points (x, y), normal forces, feet."""
        pts, fz, foot = [], [], []
        feet, floor, foot_of = self._feet, self._floor, self._foot_of
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            pair = info.point_pair()
            a, b = pair.id_A, pair.id_B
            if a in feet and b in floor:
                sign, g = -1.0, a  # contact_force() acts on B (the floor): the foot feels −f
            elif b in feet and a in floor:
                sign, g = 1.0, b
            else:
                continue
            x, y, _ = info.contact_point().tolist()
            pts.append((x, y))
            fz.append(sign * info.contact_force().tolist()[2])
            foot.append(foot_of[g])
        return pts, fz, foot

    def contacts(self, results: ContactResults
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The feet–floor contact points (n, 2) [m], their normal forces (n,)
        [N] (the force on the foot along world +z) and their feet (n,) (0
        left, 1 right)."""
        pts, fz, foot = self._feet_contacts(results)
        return (np.asarray(pts, dtype=float).reshape(-1, 2), np.asarray(fz, dtype=float),
                np.asarray(foot, dtype=int))

    def polygon_sites(self, plant_state, feet) -> np.ndarray:
        """The world (x, y) of the contact sites (n, 2) of the ``feet`` (0, 1)
        with the plant at the positions of ``plant_state`` (q, v) [m]."""
        plant, kin = self._plant, self._kin
        plant.SetPositions(kin, np.asarray(plant_state)[:self._nq])
        out = [plant.EvalBodyPoseInWorld(kin, self._foot_bodies[f])
               .multiply(self._sites[f].T).T[:, :2]
               for f in sorted(set(int(f) for f in feet))]
        return np.concatenate(out) if out else np.zeros((0, 2))

    def _Update(self, context, discrete_state):
        pts, fz, foot = self._feet_contacts(self.contact_results_input.Eval(context))
        lo = self._min_force
        kept = [k for k, f in enumerate(fz) if f > lo]
        if not kept:
            return
        if len(kept) < len(fz):
            pts, fz, foot = ([v[k] for k in kept] for v in (pts, fz, foot))
        pts, fz = np.array(pts, dtype=float), np.array(fz, dtype=float)
        total = float(np.sum(fz))
        cop = (fz @ pts) / total
        sites = self.polygon_sites(self.plant_state_input.Eval(context), foot)
        discrete_state.set_value(self._cop_index, cop)
        discrete_state.set_value(self._margin_index, [hull_margin(cop, sites)])
        discrete_state.set_value(self._force_index, [total])
