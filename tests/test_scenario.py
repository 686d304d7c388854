"""Every scenario file in diagrams/ loads into the typed Scenario and validates;
the defaults are the real robot's (multibody, the NAO's sensors, the default
profile), the study scenario's sensor errors the documented ones; bases,
presets, profiles and the robot section resolve as documented."""

import math

import numpy as np
import pytest
from helpers import STUDY

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.scenario import (
    Scenario,
    ScenarioError,
    bundled_scenarios,
    load_scenario,
    parse_scenario,
)
from cartpush_drake.systems.encoders import ENCODER_12BIT

FILES = bundled_scenarios()
BASES = sorted((DIAGRAMS_DIR / "base").glob("*.yaml"))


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


@pytest.mark.parametrize("path", BASES, ids=[f.stem for f in BASES])
def test_bases_load_and_are_not_listed(path):
    """Each base of diagrams/base/ loads and validates, and is not one of the
    runnable bundled scenarios."""
    assert isinstance(load_scenario(path), Scenario)
    assert path not in FILES


def test_defaults_are_the_real_robots():
    """Defaults: multibody, T = 10 ms, 0.75 s steps of 3 cm with the ZMP 15 mm
    ahead, Zc 0.26 m, Mc 5.305 kg, mu 0.07, the NAO's sensors, hand-height
    lever arms and the default profile."""
    s = parse_scenario("{}")
    assert s.model == "multibody" and s.profile == "default"
    assert s.preview.period == 0.01 and s.preview.n_preview == 150
    assert s.walk.step_period == 0.75 and s.walk.step_length == 0.03
    assert s.walk.zmp_forward_offset == 0.015
    assert s.preview.com_height == 0.26 and s.preview.robot_mass == 5.305
    assert s.preview.friction_coefficient == 0.07 == s.reduced.friction_coefficient
    assert s.sensors.fsr.noise_std == 0.3 and s.sensors.tare.enabled
    assert s.preview.lever_arm.source == "hand_height" == s.observer.lever_arm.source
    assert s.estimator.mode == "changes" and s.scheduler.trigger == "change"


def test_reduced_needs_the_paper_profile():
    """model: reduced with the default profile is a one-line error naming
    profile: paper; with it, it loads."""
    with pytest.raises(ScenarioError, match="profile: paper") as e:
        parse_scenario("model: reduced")
    assert "\n" not in str(e.value)
    assert parse_scenario("model: reduced\nprofile: paper\nsensors: {preset: ideal}").model \
        == "reduced"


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
        parse_scenario("model: reduced\nprofile: paper\nduration: 3.0\n"
                       "load: {mass_kg: 2.0, time: 4.0}\n")
    s = parse_scenario("model: reduced\nprofile: paper\nduration: 6.0\n"
                       "load: {mass_kg: 2.0, time: 4.0}\n")
    s.duration = 2.0
    warnings = simulate(s).metrics["warnings"]
    assert any("4 s come after the end of the run (2 s)" in w for w in warnings)
