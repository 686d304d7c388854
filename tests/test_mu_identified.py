"""``robot: {mu_file}``: the controller's and the estimator's rolling
coefficient come from a ``study identify-mu`` result, as on a new floor."""

import json

import pytest

from cartpush_drake.scenario import ScenarioError, load_scenario, parse_scenario


def _fit(tmp_path, flat=0.0735, carpet=0.152):
    path = tmp_path / "identify_mu.json"
    path.write_text(json.dumps({"study": "identify-mu", "floors": {
        "flat": {"mu_fit": flat}, "carpet": {"mu_fit": carpet}}}))
    return path


def test_identified_mu_replaces_both(tmp_path):
    """The fit of the scenario's floor (a path relative to the scenario file)
    becomes preview.friction_coefficient and estimator.friction_coefficient;
    ``robot.mu_floor`` picks another entry."""
    _fit(tmp_path)
    scenario = tmp_path / "s.yaml"
    scenario.write_text("robot: {mu_file: identify_mu.json}\n")
    s = load_scenario(scenario)
    assert s.preview.friction_coefficient == 0.0735
    assert s.estimator.friction_coefficient == 0.0735
    scenario.write_text("floor: {kind: carpet}\nrobot: {mu_file: identify_mu.json}\n")
    assert load_scenario(scenario).preview.friction_coefficient == 0.152
    scenario.write_text("robot: {mu_file: identify_mu.json, mu_floor: carpet}\n")
    assert load_scenario(scenario).estimator.friction_coefficient == 0.152


def test_default_is_the_nominal_value():
    """Without a ``robot.mu_file`` the bundled scenarios keep the nominal 0.07;
    ``robot.mu`` sets both copies."""
    s = load_scenario("fig8_experiment")
    assert s.robot.mu_file == "" and s.robot.mu == 0.07
    assert s.preview.friction_coefficient == 0.07
    assert s.estimator.friction_coefficient == 0.07
    s = load_scenario("events/carpet_4kg")
    assert s.preview.friction_coefficient == 0.15 == s.estimator.friction_coefficient


@pytest.mark.parametrize("text, message", [
    ("robot: {mu_file: missing.json}", "robot.mu_file"),
    ("floor: {kind: slope}\nrobot: {mu_file: FIT}", "no identify-mu fit"),
    ("mu: {source: identified}", "unknown key 'mu'"),
])
def test_bad_mu_settings_are_one_line_errors(tmp_path, text, message):
    """A missing file, a floor without a fit or the old ``mu:`` section is a
    one-line ScenarioError naming the problem."""
    fit = _fit(tmp_path)
    text = text.replace("FIT", str(fit))
    with pytest.raises(ScenarioError, match=message) as e:
        parse_scenario(text, base_dir=tmp_path)
    assert "\n" not in str(e.value)
