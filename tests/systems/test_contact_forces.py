"""ContactForces: the one pass over the contacts against the FsrSensors' and
RollingResistance's former passes of their own."""

from __future__ import annotations

import numpy as np
import pytest

from cartpush_drake.diagrams.standing import build_standing_scene
from cartpush_drake.robots import nao as N
from cartpush_drake.systems.contact_forces import ContactForces


def _reference(plant, scene_graph, nao, wheel_bodies, results):
    """The previous implementations: FSR spheres by geometry name, wheels by
    body index (bodyA, then bodyB)."""
    inspector = scene_graph.model_inspector()
    name = plant.GetModelInstanceName(nao)
    fsr_of = {}
    for body_name in (N.LEFT_FOOT_BODY, N.RIGHT_FOOT_BODY):
        for gid in plant.GetCollisionGeometriesForBody(plant.GetBodyByName(body_name, nao)):
            full = inspector.GetName(gid)
            if full.startswith(f"{name}::") and full[len(name) + 2:] in N.FSR_NAMES:
                fsr_of[gid] = N.FSR_NAMES.index(full[len(name) + 2:])
    wheel_of = {int(b.index()): k for k, b in enumerate(wheel_bodies)}
    force, px, py, located = [0.0] * 8, [0.0] * 8, [0.0] * 8, [0.0] * 8
    wheels = np.zeros(len(wheel_bodies))
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        pair = info.point_pair()
        f, n = info.contact_force(), pair.nhat_BA_W
        k = fsr_of.get(pair.id_A, fsr_of.get(pair.id_B))
        if k is not None:
            fn = -(f[0] * n[0] + f[1] * n[1] + f[2] * n[2])
            p = info.contact_point()
            w_old = force[k]
            force[k] = w_old + fn
            if force[k] != 0.0:
                px[k] = (px[k] * w_old + p[0] * fn) / force[k]
                py[k] = (py[k] * w_old + p[1] * fn) / force[k]
            located[k] = 1.0
        w = wheel_of.get(int(info.bodyA_index()), wheel_of.get(int(info.bodyB_index())))
        if w is not None:
            wheels[w] += abs(f[0] * n[0] + f[1] * n[1] + f[2] * n[2])
    return np.array(force + px + py + located), wheels


def test_contact_forces_equal_the_separate_passes():
    """The NAO standing 0.3 s holding the cart: ContactForces' fsr_contacts
    (forces, contact x, y, located of the 8 FSR spheres) and
    wheel_normal_forces equal, bit for bit, the former separate passes over
    the same contact results; the FSRs carry the robot (> 40 N, at least 4
    spheres in contact) and the wheels the cart's weight m g to 10 % (the
    hands hold a share of it)."""
    scene = build_standing_scene()
    scene.simulator.AdvanceTo(0.3)
    plant, cart = scene.plant, scene.cart
    results = plant.get_contact_results_output_port().Eval(scene.plant_context)
    cf = ContactForces(plant, scene.scene_graph, scene.nao, cart.wheel_bodies)
    ctx = cf.CreateDefaultContext()
    cf.contact_results_input.FixValue(ctx, results)
    fsr_ref, wheels_ref = _reference(plant, scene.scene_graph, scene.nao,
                                     cart.wheel_bodies, results)
    fsr = cf.fsr_contacts_output.Eval(ctx)
    wheels = cf.wheel_normal_forces_output.Eval(ctx)
    assert np.array_equal(fsr, fsr_ref)
    assert np.array_equal(wheels, wheels_ref)
    assert fsr[0:8].sum() > 40.0 and fsr[24:32].sum() >= 4
    m = sum(plant.get_body(i).default_mass() for i in plant.GetBodyIndices(cart.model_instance))
    g = abs(plant.gravity_field().gravity_vector()[2])
    assert wheels.sum() == pytest.approx(m * g, rel=0.1)


def test_contact_forces_refuses_a_nao_without_fsr_spheres():
    """A NAO with plate soles has no FSR spheres: ContactForces refuses it."""
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.systems.framework import DiagramBuilder

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), builder)
    nao = N.add_nao(plant, sole="plate")
    plant.Finalize()
    with pytest.raises(ValueError, match="FSR spheres"):
        ContactForces(plant, scene_graph, nao)
