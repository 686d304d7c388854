"""The scenario's ``plant:`` section reaches the multibody diagram: every
realism term is built into the plant or the sensors, and nothing of it into
the robot's model side."""

import pytest

from cartpush_drake.diagrams import make_diagram
from cartpush_drake.scenario import ScenarioError, load_scenario, parse_scenario


@pytest.fixture(scope="module")
def built():
    """The robustness study's scenario (every realism term on), built."""
    return make_diagram(load_scenario("study_robustness"))


def test_sensor_terms_reach_the_sensors(built):
    """FSR latency, non-linearity, hysteresis and the plate sole are in the
    FSR model; the IMU latency in the IMU model."""
    s = built.scenario.plant
    fsr = built.parts["fsr"]._config
    assert (fsr.latency_ticks, fsr.nonlinearity, fsr.hysteresis, fsr.sole) == (
        s.sensors.fsr_latency_ticks, s.sensors.fsr_nonlinearity, s.sensors.fsr_hysteresis,
        "plate")
    assert built.parts["imu"]._config.latency_ticks == s.sensors.imu_latency_ticks


def test_plate_sole_and_cart_terms_are_in_the_plant(built):
    """The soles touch the floor at their corners (no FSR sphere collides);
    the cart has two swivel casters and a handle spring."""
    plant, nao = built.plant, built.parts["nao"]
    inspector = built.parts["scene_graph"].model_inspector()
    names = {inspector.GetName(g) for b in plant.GetBodyIndices(nao)
             for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))}
    assert sum("sole_" in n for n in names) == 8
    assert not any("fsr" in n for n in names)
    cart = built.parts["cart"]
    assert len(cart.caster_joints) == 2
    assert cart.handle_spring is not None


def test_off_by_default():
    """A scenario without ``plant:`` has FSR spheres, fixed wheels, no handle
    spring and no sensor latency."""
    b = make_diagram(parse_scenario("model: multibody\nduration: 1.0\n"))
    assert b.parts["fsr"]._config.sole == "spheres"
    assert b.parts["fsr"]._config.latency_ticks == 0
    assert b.parts["cart"].caster_joints == []
    assert b.parts["cart"].handle_spring is None


@pytest.mark.parametrize("text, message", [
    ("model: multibody\nsensors: {fsr: {latency_ticks: 2}}", "plant.sensors.fsr_latency_ticks"),
    ("model: multibody\nsensors: {fsr: {sole: plate}}", "plant.sole"),
    ("model: multibody\nplant: {sole: box}", "plant.sole must be"),
    ("model: reduced\nprofile: paper\nplant: {masses: {mass_rel: 0.1}}",
     "need model: multibody"),
])
def test_realism_lives_in_the_plant_section(text, message):
    """The plant's effects are set in ``plant:`` only (one place), and only
    for the multibody model: a one-line error says where."""
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(text)
