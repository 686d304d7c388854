"""Every scenario file in diagrams/ loads into the typed Scenario and validates;
the defaults are the paper's and the study scenario's sensor errors the
documented ones."""

import math

import numpy as np
import pytest
from helpers import STUDY

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.scenario import Scenario, ScenarioError, load_scenario, parse_scenario
from cartpush_drake.systems.encoders import ENCODER_12BIT

FILES = sorted(DIAGRAMS_DIR.rglob("*.yaml"))


def test_there_are_scenarios():
    """The paper's reduced scenarios are present."""
    names = {f.stem for f in FILES}
    assert {"fig4_model_validation", "fig7a_friction_only", "fig7b_inertia_only",
            "fig7c_full", "reduced_observer_auto"} <= names


@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_scenario_loads(path):
    """Each file loads with yaml_load_typed, validates and has a description."""
    s = load_scenario(path)
    assert isinstance(s, Scenario)
    assert s.name == path.stem
    assert s.description


def test_defaults_are_the_papers():
    """Walking defaults: T = 10 ms, 0.75 s steps, 4 cm, Zc 0.26 m, Mc 5.305 kg, mu 0.07."""
    s = parse_scenario("{}")
    assert s.preview.period == 0.01 and s.preview.n_preview == 150
    assert s.walk.step_period == 0.75 and s.walk.step_length == 0.04
    assert s.preview.com_height == 0.26 and s.preview.robot_mass == 5.305
    assert s.preview.friction_coefficient == 0.07 == s.reduced.friction_coefficient


def test_validation_messages_are_one_line():
    """Errors name the field and fit on one line."""
    with pytest.raises(ScenarioError) as e:
        parse_scenario("load: {mass_kg: -1}")
    assert "load.mass_kg" in str(e.value) and "\n" not in str(e.value)


def test_study_defaults_are_the_documented_figures():
    """The study scenario's default sensor errors are those documented in
    diagrams/study_mass_accuracy.yaml: FSR 0.3 N noise, one +1 N bias, 0.025 N
    steps; IMU 0.05 m/s² noise and bias, 0.01 rad/s gyro noise, 0.1°
    orientation noise, 0.25°/0.5° roll/pitch bias; 12-bit encoders; tare on."""
    f, i, e, t = (STUDY.sensors.fsr, STUDY.sensors.imu, STUDY.sensors.encoders,
                  STUDY.sensors.tare)
    assert f.noise_std == 0.3 and f.bias == [1.0] + [0.0] * 7 and f.quantization == 0.025
    assert i.accel_noise_std == 0.05 and i.accel_bias == [0.05] * 3
    assert i.gyro_noise_std == 0.01
    assert math.degrees(i.orientation_noise_std) == pytest.approx(0.1)
    assert np.allclose(np.degrees(i.orientation_bias), [0.25, 0.5, 0.0])
    assert e.resolution == pytest.approx(ENCODER_12BIT)
    assert t.enabled and t.source == "plan"


def test_a_load_after_the_end_is_an_error_in_a_file_and_a_warning_in_a_cut(tmp_path):
    """A scenario file whose load comes at or after its end is a one-line
    error; a run cut short programmatically (as --duration does) reports the
    loads it did not apply in its warnings."""
    from cartpush_drake.scenario import ScenarioError, parse_scenario
    from cartpush_drake.simulation import simulate

    with pytest.raises(ScenarioError, match="at or after the end of the run"):
        parse_scenario("model: reduced\nduration: 3.0\nload: {mass_kg: 2.0, time: 4.0}\n")
    s = parse_scenario("model: reduced\nduration: 6.0\nload: {mass_kg: 2.0, time: 4.0}\n")
    s.duration = 2.0
    warnings = simulate(s).metrics["warnings"]
    assert any("4 s come after the end of the run (2 s)" in w for w in warnings)
