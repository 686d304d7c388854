"""ContactForces: one pass over the plant's point contacts for the plant-side sensors.

Two plant-side models read the plant's ``ContactResults`` at the same 10 ms
ticks: the FSRs (:class:`~cartpush_drake.systems.fsr_sensors.FsrSensors`,
the normal force and contact point of each FSR sphere) and the cart's
rolling resistance
(:class:`~cartpush_drake.systems.rolling_resistance.RollingResistance`, the
normal force of each wheel). Each pass over the contacts costs Python calls
per contact; this system makes one (:func:`point_contact_loads`) and serves
both from it.

Its outputs are computed, not held (no state, no event): both come from one
cache entry of the ``contact_results`` input, so the pass runs once per new
set of contact results that is pulled, i.e. once per tick when the two
consumers update at the same tick, and each consumer reads the contact results
of the instant of its own update, exactly as when it reads ``contact_results``
itself (the same values, bit for bit: both use :func:`point_contact_loads`).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from cartpush_drake.robots import nao as nao_model


def point_contact_loads(results, fsr_of_geometry: dict, wheel_of_geometry: dict,
                        n_fsr: int, n_wheel: int):
    """One pass over the point contacts of ``results``.

    Args:
        results: the plant's ``ContactResults``.
        fsr_of_geometry: geometry id -> FSR index (the FSR spheres).
        wheel_of_geometry: geometry id -> wheel index (the wheels' collision
            geometries).
        n_fsr, n_wheel: the numbers of FSRs and of wheels.

    Returns:
        ``(force, px, py, located, N)``: per FSR the compressive normal force
        [N] and the world (x, y) of its contact point [m] (the force-weighted
        mean of several contacts of one sphere) and whether it has a contact;
        per wheel the magnitude of its normal contact force [N]. Lists of
        floats (bools for ``located``).
    """
    force = [0.0] * n_fsr
    px = [0.0] * n_fsr
    py = [0.0] * n_fsr
    located = [False] * n_fsr
    N = [0.0] * n_wheel
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        pair = info.point_pair()
        id_A, id_B = pair.id_A, pair.id_B
        k = fsr_of_geometry.get(id_A)
        if k is None:
            k = fsr_of_geometry.get(id_B)
        w = wheel_of_geometry.get(id_A)
        if w is None:
            w = wheel_of_geometry.get(id_B)
        if k is None and w is None:
            continue
        # contact_force() acts on B, nhat_BA_W points from B into A: the
        # compressive normal force on a body is -f·nhat whichever side it is on.
        f = info.contact_force()
        nhat = pair.nhat_BA_W
        f_dot_n = f[0] * nhat[0] + f[1] * nhat[1] + f[2] * nhat[2]
        if w is not None:
            N[w] += abs(f_dot_n)
        if k is None:
            continue
        fn = -f_dot_n
        p = info.contact_point()
        # Several contacts of one sphere (e.g. ground and cart): the
        # position is their force-weighted mean.
        w_old = force[k]
        force[k] = w_old + fn
        if force[k] != 0.0:
            px[k] = (px[k] * w_old + p[0] * fn) / force[k]
            py[k] = (py[k] * w_old + p[1] * fn) / force[k]
        located[k] = True
    return force, px, py, located, N


def fsr_geometries(plant: MultibodyPlant, scene_graph: SceneGraph,
                   instance: ModelInstanceIndex) -> dict:
    """geometry id -> FSR index (order ``nao.FSR_NAMES``) of the NAO's FSR
    spheres (empty for a NAO without them, e.g. ``sole="plate"``)."""
    inspector = scene_graph.model_inspector()
    model_name = plant.GetModelInstanceName(instance)
    index_of = {f"{model_name}::{name}": k for k, name in enumerate(nao_model.FSR_NAMES)}
    out = {}
    for body_name in (nao_model.LEFT_FOOT_BODY, nao_model.RIGHT_FOOT_BODY):
        body = plant.GetBodyByName(body_name, instance)
        for gid in plant.GetCollisionGeometriesForBody(body):
            k = index_of.get(inspector.GetName(gid))
            if k is not None:
                out[gid] = k
    return out


def wheel_geometries(plant: MultibodyPlant, wheel_bodies) -> dict:
    """geometry id -> wheel index of every collision geometry of the
    ``wheel_bodies`` (in their order)."""
    return {gid: k for k, body in enumerate(wheel_bodies)
            for gid in plant.GetCollisionGeometriesForBody(body)}


class ContactForces(LeafSystem):
    """The FSR spheres' and the wheels' contact loads from one pass over the contacts.

    .. pydrake_system::

        name: ContactForces
        input_ports:
        - contact_results
        output_ports:
        - fsr_contacts
        - wheel_normal_forces

    Ports:
        contact_results: ``plant.get_contact_results_output_port()``.
        fsr_contacts: 32 values, 8 each (order ``nao.FSR_NAMES``): the FSR
            spheres' normal forces [N], the world x and y of their contact
            points [m], and 1 for a sphere with a contact, else 0 (the
            ``fsr_contacts`` input of
            :class:`~cartpush_drake.systems.fsr_sensors.FsrSensors`).
        wheel_normal_forces: each wheel's normal contact force [N] (the
            ``wheel_normal_forces`` input of
            :class:`~cartpush_drake.systems.rolling_resistance.RollingResistance`).

    Args:
        plant: the finalized plant.
        scene_graph: its SceneGraph.
        instance: the NAO model instance (FSR spheres: ``sole="spheres"``).
        wheel_bodies: the cart's wheel bodies (none: an empty output).
    """

    def __init__(self, plant: MultibodyPlant, scene_graph: SceneGraph,
                 instance: ModelInstanceIndex, wheel_bodies=()):
        super().__init__()
        self._n_fsr = len(nao_model.FSR_NAMES)
        self._fsr_of = fsr_geometries(plant, scene_graph, instance)
        if len(self._fsr_of) != self._n_fsr:
            raise ValueError(f"ContactForces: found {len(self._fsr_of)} of {self._n_fsr}"
                             " FSR spheres (a NAO added with sole='plate' has none)")
        self._n_wheel = len(wheel_bodies)
        self._wheel_of = wheel_geometries(plant, wheel_bodies)
        self.contact_results_input = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self._loads = self.DeclareCacheEntry(
            description="contact loads",
            value_producer=ValueProducer(
                allocate=AbstractValue.Make(np.zeros(4 * self._n_fsr + self._n_wheel)).Clone,
                calc=self._CalcLoads),
            prerequisites_of_calc={
                self.input_port_ticket(self.contact_results_input.get_index())})
        n = 4 * self._n_fsr
        self.fsr_contacts_output = self.DeclareVectorOutputPort(
            "fsr_contacts", BasicVector(n),
            lambda context, out: out.SetFromVector(self._loads.Eval(context)[:n]),
            {self._loads.ticket()})
        self.wheel_normal_forces_output = self.DeclareVectorOutputPort(
            "wheel_normal_forces", BasicVector(self._n_wheel),
            lambda context, out: out.SetFromVector(self._loads.Eval(context)[n:]),
            {self._loads.ticket()})

    @property
    def loads_cache_entry(self):
        """The cache entry both outputs read (the one pass; for benchmarks)."""
        return self._loads

    def _CalcLoads(self, context, value):
        force, px, py, located, N = point_contact_loads(
            self.contact_results_input.Eval(context), self._fsr_of, self._wheel_of,
            self._n_fsr, self._n_wheel)
        value.set_value(np.array(force + px + py + [float(x) for x in located] + N))
