"""Perturbed link masses: the simulated NAO differs from its model, the
robot's side (kinematic CoM, walking IK) keeps the model."""

import numpy as np
import pytest

from cartpush_drake.diagrams import make_diagram
from cartpush_drake.robots.mass_perturbation import MassPerturbationConfig, perturbed_links
from cartpush_drake.scenario import parse_scenario
from cartpush_drake.simulation import initialize_multibody

_TEXT = """
profile: paper
sensors: {preset: ideal}
duration: 1.0
random_seed: 3
load: {mass_kg: 0.0}
plant: {masses: {mass_rel: 0.1, com_offset_m: 0.005}}
"""


@pytest.fixture(scope="module")
def built():
    """The multibody diagram with ±10 % link masses and ±5 mm CoM offsets."""
    built = make_diagram(parse_scenario(_TEXT))
    context = built.diagram.CreateDefaultContext()
    initialize_multibody(built, context)
    return built, context


def test_draw_is_bounded_and_seeded(built):
    """Every link's mass is within ±10 % of the model and its CoM within
    ±5 mm per axis; the same seed draws the same links, another seed others."""
    b, _ = built
    plant, nao = b.plant, b.parts["nao"]
    default = plant.CreateDefaultContext()
    links = b.parts["links"]
    assert len(links) >= 25
    for name, (m, p) in links.items():
        body = plant.GetBodyByName(name, nao)
        m0 = body.get_mass(default)
        assert abs(m / m0 - 1.0) <= 0.1 + 1e-12
        assert np.max(np.abs(p - body.CalcCenterOfMassInBodyFrame(default))) <= 0.005 + 1e-12
    cfg = MassPerturbationConfig(0.1, 0.005)
    again = perturbed_links(plant, nao, cfg, 3)
    other = perturbed_links(plant, nao, cfg, 4)
    assert all(np.array_equal(again[k][1], links[k][1]) and again[k][0] == links[k][0]
               for k in links)
    assert any(other[k][0] != links[k][0] for k in links)


def test_plant_com_moves_but_the_models_do_not(built):
    """At the same joint angles the run's plant has another mass and CoM than
    the model, while the kinematic CoM's and the walking IK's scratch contexts
    (the robot's model) keep the nominal 5.305 kg and its CoM; the true-CoM
    monitor sees the perturbed robot."""
    b, context = built
    plant, nao = b.plant, b.parts["nao"]
    pc = plant.GetMyContextFromRoot(context)
    default = plant.CreateDefaultContext()
    plant.SetPositions(default, nao, plant.GetPositions(pc, nao))
    m_true = plant.CalcTotalMass(pc, [nao])
    m_model = plant.CalcTotalMass(default, [nao])
    assert m_model == pytest.approx(5.305, abs=0.01)
    assert abs(m_true - m_model) > 0.01  # the draw changed the total mass
    c_true = plant.CalcCenterOfMassPositionInWorld(pc, [nao])
    c_model = plant.CalcCenterOfMassPositionInWorld(default, [nao])
    assert np.linalg.norm(c_true - c_model) > 5e-4  # > 0.5 mm apart
    for name in ("kinematic_com", "walking_ik"):
        kin = b.parts[name]._kin
        assert plant.CalcTotalMass(kin, [nao]) == pytest.approx(m_model, abs=1e-12)
    monitor = b.parts["monitor"]
    assert plant.CalcTotalMass(monitor._scratch, [nao]) == pytest.approx(m_true, abs=1e-12)


def test_off_by_default():
    """Without ``plant.masses`` nothing is drawn and the run's plant is the model."""
    b = make_diagram(parse_scenario("model: multibody\nduration: 1.0\n"))
    context = b.diagram.CreateDefaultContext()
    initialize_multibody(b, context)
    pc = b.plant.GetMyContextFromRoot(context)
    assert b.parts["links"] == {}
    assert b.plant.CalcTotalMass(pc, [b.parts["nao"]]) == pytest.approx(5.3054, abs=1e-3)
