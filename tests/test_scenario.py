"""Every scenario file in diagrams/ loads into the typed Scenario and validates."""

import pytest

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.scenario import Scenario, ScenarioError, load_scenario, parse_scenario

FILES = sorted(DIAGRAMS_DIR.glob("*.yaml"))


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
