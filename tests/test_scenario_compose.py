"""Composition of scenario files: ``base:`` chains, ``preset:`` keys, the
robot-side ``profile:``, the ``robot:`` section as the one source of the
systems' robot-side copies, and the resolved dump loading again."""

import pytest
from pydrake.common.yaml import yaml_dump_typed

from cartpush_drake.presets import nao_sensors
from cartpush_drake.realism import PlantConfig
from cartpush_drake.robots.cart_realism import CartRealismConfig
from cartpush_drake.scenario import (
    Scenario,
    ScenarioError,
    load_scenario,
    parse_scenario,
    resolve_robot,
)
from cartpush_drake.yaml_schema import resolve_annotations


def _one_line_error(text, match, **kw):
    with pytest.raises(ScenarioError, match=match) as e:
        parse_scenario(text, **kw)
    assert "\n" not in str(e.value)


def test_base_chain_reads_each_file_on_top_of_its_base(tmp_path):
    """a.yaml -> b.yaml -> a bundled scenario: each file's keys win over its
    base's, nested sections merge key by key and a list replaces as a whole."""
    (tmp_path / "b.yaml").write_text(
        "base: events/load_at_3s\nduration: 9.0\nwalk: {step_length: 0.02}\n"
        "multibody: {shove_force: [1.0, 2.0]}\n")
    (tmp_path / "a.yaml").write_text(
        "base: b\nwalk: {foot_width: 0.11}\nmultibody: {shove_force: [3.0, 4.0]}\n")
    s = load_scenario(tmp_path / "a.yaml")
    assert s.random_seed == 7 and s.load.events[0].time == 3.0  # the bundled base
    assert s.duration == 9.0 and s.walk.step_length == 0.02 and s.walk.foot_width == 0.11
    assert s.multibody.shove_force == [3.0, 4.0]
    assert s.name == "a"


def test_base_cycle_and_missing_base_are_one_line_errors(tmp_path):
    """A base that names itself through another file, or one that does not
    exist, is a one-line ScenarioError."""
    (tmp_path / "x.yaml").write_text("base: y\n")
    (tmp_path / "y.yaml").write_text("base: x\n")
    with pytest.raises(ScenarioError, match="base cycle") as e:
        load_scenario(tmp_path / "x.yaml")
    assert "\n" not in str(e.value)
    _one_line_error("base: no_such_scenario\n", "base 'no_such_scenario' not found",
                    base_dir=tmp_path)


def test_preset_then_the_files_keys():
    """base -> the section's preset -> the file's keys: the NAO sensors with
    only the FSR noise changed; the realistic plant and the realistic cart
    alone."""
    s = parse_scenario("sensors: {preset: ideal}\n")
    assert s.sensors.fsr.noise_std == 0.0 and not s.sensors.tare.enabled
    s = parse_scenario("sensors: {preset: nao, fsr: {noise_std: 0.5}}\n")
    nao = nao_sensors()
    assert s.sensors.fsr.noise_std == 0.5 and s.sensors.fsr.bias == nao.fsr.bias
    assert s.sensors.imu == nao.imu and s.sensors.tare == nao.tare
    assert parse_scenario("plant: {preset: realistic}").plant == PlantConfig.realistic()
    s = parse_scenario("plant: {cart: {preset: realistic, viscous_drag: 0.2}}")
    assert s.plant.cart.viscous_drag == 0.2 and s.plant.cart.casters
    assert s.plant.servos == PlantConfig().servos
    assert CartRealismConfig.realistic().viscous_drag == 0.1


def test_realistic_plant_is_the_robustness_studys():
    """PlantConfig.realistic() is what study_robustness names."""
    assert load_scenario("study_robustness").plant == PlantConfig.realistic()
    assert PlantConfig.realistic().sole == "plate"
    assert PlantConfig.realistic().masses.mass_rel == 0.1


def test_unknown_preset_is_a_one_line_error_listing_the_known_ones():
    """An unknown preset name lists the section's presets; a preset on a
    section without presets lists the sections that have them."""
    _one_line_error("sensors: {preset: cheap}", r"unknown preset 'cheap' \(one of: nao, ideal\)")
    _one_line_error("walk: {preset: fast}", "walk has no presets.*sensors")


def test_derived_key_is_an_error_naming_the_robot_key():
    """Writing a robot-side copy with another value than robot gives is a
    one-line error naming the robot. key; the same value is accepted."""
    _one_line_error("preview: {robot_mass: 5.0}", "preview.robot_mass is derived from "
                    "robot.mass_kg: set robot.mass_kg instead")
    _one_line_error("estimator: {friction_coefficient: 0.1}", "robot.mu")
    _one_line_error("floor: {kind: incline, slope_deg: 5.0}\nobserver: {slope_deg: 3.0}",
                    "observer.slope_deg is derived from robot.slope_deg")
    assert parse_scenario("preview: {robot_mass: 5.305}").preview.robot_mass == 5.305


def test_robot_section_fills_every_copy():
    """robot.mass_kg, com_height_m, control_period_s, mu, slope_deg and
    cart_mass_kg reach the preview, observer, estimator and scheduler configs;
    the slope defaults to the incline floor's, the cart mass to the model's."""
    s = parse_scenario("robot: {mass_kg: 5.5, com_height_m: 0.25, control_period_s: 0.005,"
                       " mu: 0.1, slope_deg: 2.0, cart_mass_kg: 1.0}")
    assert s.preview.robot_mass == 5.5 == s.observer.robot_mass
    assert s.preview.com_height == 0.25 == s.observer.com_height
    assert s.preview.period == 0.005
    assert s.preview.friction_coefficient == 0.1 == s.estimator.friction_coefficient
    assert s.observer.slope_deg == 2.0 == s.scheduler.slope_deg == s.estimator.slope_deg
    assert s.scheduler.cart_mass_kg == 1.0
    s = parse_scenario("floor: {kind: incline, slope_deg: -4.0}")
    assert s.observer.slope_deg == -4.0 and s.scheduler.cart_mass_kg == s.cart.own_mass
    s = parse_scenario("floor: {kind: slope, slope_deg: 4.0}")  # a ramp: level robot
    assert s.observer.slope_deg == 0.0 and s.scheduler.cart_mass_kg == 0.0


def test_resolve_robot_for_a_scenario_built_in_python():
    """resolve_robot returns a new scenario with the copies derived; the
    argument keeps its values."""
    s = Scenario()
    s.robot.mass_kg = 6.0
    r = resolve_robot(s)
    assert r.preview.robot_mass == 6.0 == r.observer.robot_mass
    assert s.preview.robot_mass == 5.305


def test_profile_paper_and_default():
    """profile: paper gives the systems' own defaults with the nearest gains
    and the time trigger; the default profile the real robot's settings; a
    file's own keys win over either."""
    p = parse_scenario("profile: paper")
    assert p.estimator.mode == "windows" and p.estimator.skip_steps == 1
    assert p.scheduler.mode == "nearest" and p.scheduler.trigger == "time"
    assert p.observer.estimate == "lowpass" and p.preview.lever_arm.source == "com_height"
    assert not p.sensors.fault_detection
    d = parse_scenario("{}")
    assert d.estimator.mode == "changes" and d.estimator.change_threshold_kg == 0.6
    assert d.estimator.rolling_gate and d.observer.vertical_load == "measured"
    assert d.scheduler.mode == "interpolate" and d.scheduler.ramp_reference_kg == 4.0
    assert d.sensors.fault_detection
    assert parse_scenario("profile: paper\nestimator: {skip_steps: 2}").estimator.skip_steps == 2
    _one_line_error("profile: custom", r"unknown profile 'custom' \(one of: default, paper\)")


def test_profile_of_a_base_is_inherited(tmp_path):
    """A file without profile: takes its base's (fig8_experiment is paper)."""
    (tmp_path / "f.yaml").write_text("base: fig8_experiment\nduration: 20.0\n")
    assert load_scenario(tmp_path / "f.yaml").estimator.mode == "windows"


@pytest.mark.parametrize("name", ["fig8_experiment", "incline_up_5deg", "events/carpet_4kg",
                                  "fig7a_friction_only", "study_robustness"])
def test_the_resolved_dump_loads_again(name):
    """The yaml_dump_typed of a loaded scenario (what every run writes as
    scenario.yaml, derived copies included) loads again to the same values."""
    resolve_annotations(Scenario)
    s = load_scenario(name)
    again = parse_scenario(yaml_dump_typed(s))
    assert yaml_dump_typed(again) == yaml_dump_typed(s)


def test_sweep_overrides_go_through_the_robot_section():
    """A sweep override of robot.mu reaches both copies; an override of a
    derived copy is a one-line SweepError naming the robot. key; Drake's plant
    settings are override paths too."""
    from cartpush_drake.sweep.spec import SweepError, apply_overrides

    base = load_scenario("fig8_experiment")
    s = apply_overrides(base, {"robot.mu": 0.1, "multibody.plant.time_step": 0.001})
    assert s.preview.friction_coefficient == 0.1 == s.estimator.friction_coefficient
    assert s.multibody.plant.time_step == 0.001 and base.multibody.plant.time_step == 0.002
    with pytest.raises(SweepError, match="set robot.mass_kg instead") as e:
        apply_overrides(base, {"preview.robot_mass": 5.0})
    assert "\n" not in str(e.value)
