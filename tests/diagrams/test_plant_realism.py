"""The scenario's ``plant:`` section reaches the multibody diagram: every
realism term is built into the plant or the sensors, and nothing of it into
the robot's model side."""

import math

import numpy as np
import pytest

from cartpush_drake.diagrams import make_diagram
from cartpush_drake.realism import PlantConfig, PlantSensorsConfig
from cartpush_drake.scenario import ScenarioError, load_scenario, parse_scenario
from cartpush_drake.simulation import simulate
from cartpush_drake.systems.fsr_sensors import FsrSensorsConfig
from cartpush_drake.systems.imu import ImuConfig


def _uniform(seed: int, key: int, r: float) -> np.ndarray:
    """8 draws uniform in ±r from SeedSequence((seed, key))."""
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence((seed, key))))
    return rng.uniform(-r, r, 8)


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


def test_fsr_gain_errors_and_range_reach_the_fsrs(built):
    """The realistic plant's FSR gain errors (±0.1, drawn from random_seed 1000
    with the key 1 << 44) are the FsrSensors' gains (the nao sensors have none
    of their own) and its 25 N range their saturation; the drawn floor C_rr is
    the rolling resistance's."""
    fsr = built.parts["fsr"]
    assert built.scenario.plant.sensors.fsr_gain_error_range == 0.1
    draw = _uniform(1000, 1 << 44, 0.1)
    np.testing.assert_allclose(fsr.gains, 1.0 + draw, rtol=0, atol=1e-15)
    assert fsr._config.max_force == 25.0
    rr = built.diagram.GetSubsystemByName("rolling_resistance")
    assert rr._config.c_rr == built.parts["plant_c_rr"] != 0.07
    assert abs(built.parts["plant_c_rr"] / 0.07 - 1.0) <= 0.3


def test_plant_gain_errors_come_on_top_of_the_sensors():
    """sensors.fsr's gain_error list and gain_error_range draw stay; the
    plant's draw is added: gain_k = 1 + g_k + u_k(seed, 1 << 40) +
    v_k(seed, 1 << 44); the saturation is the smaller of the two max_force."""
    g = [0.02, -0.02, 0.0, 0.0, 0.0, 0.0, 0.0, 0.05]
    plant = PlantConfig(sensors=PlantSensorsConfig(fsr_gain_error_range=0.1,
                                                   fsr_max_force=25.0))
    fsr, _ = plant.sensor_configs(FsrSensorsConfig(gain_error=g, gain_error_range=0.05,
                                                   max_force=20.0), ImuConfig(), seed=7)
    np.testing.assert_allclose(fsr.gain_error, np.array(g) + _uniform(7, 1 << 44, 0.1),
                               rtol=0, atol=1e-15)
    assert (fsr.gain_error_range, fsr.max_force) == (0.05, 20.0)
    b = make_diagram(parse_scenario(
        "model: multibody\nduration: 1.0\nrandom_seed: 7\n"
        f"sensors: {{fsr: {{gain_error: {g}, gain_error_range: 0.05}}}}\n"
        "plant: {sensors: {fsr_gain_error_range: 0.1, fsr_max_force: 25.0}}\n"))
    expected = 1.0 + np.array(g) + _uniform(7, 1 << 44, 0.1) + _uniform(7, 1 << 40, 0.05)
    np.testing.assert_allclose(b.parts["fsr"].gains, expected, rtol=0, atol=1e-15)
    assert b.parts["fsr"]._config.max_force == 25.0
    for bad in ("{fsr_gain_error_range: 1.0}", "{fsr_max_force: 0.0}"):
        with pytest.raises(ScenarioError, match="plant.sensors.fsr_"):
            parse_scenario(f"model: multibody\nplant: {{sensors: {bad}}}\n")


def test_fsr_readings_saturate_at_the_plant_range():
    """Standing 0.3 s (about 6.6 N on each of the 8 FSRs) with
    plant.sensors.fsr_max_force 5 N: no reading above 5 N, and the loaded
    sensors read exactly 5 N."""
    r = simulate(parse_scenario(
        "model: multibody\nduration: 0.3\nplant: {sensors: {fsr_max_force: 5.0}}\n"),
        probes=lambda builder, measured, stack: {"raw": measured.extra["fsr_forces_raw"]})
    f = np.asarray(r.series["raw"])
    f = f if f.shape[0] == 8 else f.T
    assert f.max() == 5.0
    assert np.count_nonzero(f[:, -1] == 5.0) >= 4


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
    spring, no sensor latency, unit FSR gains, no FSR saturation and the
    floor's nominal C_rr."""
    b = make_diagram(parse_scenario("model: multibody\nduration: 1.0\n"))
    assert b.parts["fsr"]._config.sole == "spheres"
    assert b.parts["fsr"]._config.latency_ticks == 0
    assert b.parts["fsr"].gains == [1.0] * 8
    assert b.parts["fsr"]._config.max_force == math.inf
    assert b.parts["plant_c_rr"] == 0.07
    assert b.parts["cart"].caster_joints == []
    assert b.parts["cart"].handle_spring is None


@pytest.mark.parametrize("text, message", [
    ("model: multibody\nsensors: {fsr: {latency_ticks: 2}}", "plant.sensors.fsr_latency_ticks"),
    ("model: multibody\nsensors: {fsr: {sole: plate}}", "plant.sole"),
    ("model: multibody\nplant: {sole: box}", "plant.sole must be"),
    ("model: multibody\nplant: {floor_seed: -2}", "plant.floor_seed must be"),
    ("model: reduced\nprofile: paper\nplant: {masses: {mass_rel: 0.1}}",
     "need model: multibody"),
])
def test_realism_lives_in_the_plant_section(text, message):
    """The plant's effects are set in ``plant:`` only (one place), and only
    for the multibody model: a one-line error says where."""
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(text)


def test_robot_seed_fixes_the_robot_and_leaves_the_noise_to_random_seed():
    """plant.robot_seed draws the simulated robot's hardware: two runs with
    one robot seed and different random_seed have the same plant FSR gain
    errors (drawn from the robot seed's stream 1 << 44) and the same link
    masses, while −1 (the default) takes the run's random_seed."""
    def built(text):
        return make_diagram(parse_scenario(
            "model: multibody\nduration: 1.0\n" + text +
            "plant: {sensors: {fsr_gain_error_range: 0.1}, "
            "masses: {mass_rel: 0.1, com_offset_m: 0.005}, robot_seed: RS}\n"
            .replace("RS", text.split("#")[1].strip())))

    a = built("random_seed: 3 # 42\n")
    b = built("random_seed: 4 # 42\n")
    c = built("random_seed: 42 # -1\n")
    np.testing.assert_allclose(a.parts["fsr"].gains, 1.0 + _uniform(42, 1 << 44, 0.1),
                               rtol=0, atol=1e-15)
    assert a.parts["fsr"].gains == b.parts["fsr"].gains == c.parts["fsr"].gains
    la, lb, lc = (x.parts["links"] for x in (a, b, c))
    assert la.keys() == lb.keys() == lc.keys() and len(la) > 10
    for name in la:
        assert la[name][0] == lb[name][0] == lc[name][0]
        np.testing.assert_array_equal(la[name][1], lb[name][1])
    with pytest.raises(ScenarioError, match="plant.robot_seed"):
        parse_scenario("model: multibody\nplant: {robot_seed: -2}\n")
