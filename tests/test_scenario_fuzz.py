"""Bad scenario files, generated (hypothesis): loading either succeeds or fails
with a one-line ScenarioError, never another exception; a misspelt key gets a
"did you mean"; an over-long run needs the explicit allowance."""

import string

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cartpush_drake.scenario import (
    MAX_DURATION_S,
    Scenario,
    ScenarioError,
    load_scenario,
    parse_scenario,
)

KEYS = ["model", "duration", "random_seed", "load", "walk", "preview", "scheduler",
        "observer", "estimator", "reduced", "multibody", "cart", "floor", "sensors",
        "mass_kg", "time", "events", "step_length", "kind", "bias", "lever_arm", "source",
        "value", "mode", "trigger", "ramp", "drop", "duraton", "bogus", "robot", "profile",
        "base", "preset", "plant", "mu", "mu_file", "slope_deg", "cart_mass_kg"]
SCALARS = (st.none() | st.booleans() | st.integers(-10**12, 10**12)
           | st.floats(allow_nan=True, allow_infinity=True)
           | st.text(string.printable, max_size=12)
           | st.sampled_from(["reduced", "multibody", "nan", "inf", "-1e308", "carpet"]))


def _documents(keys):
    """Random YAML trees: scalars, lists and mappings whose keys are drawn
    from ``keys`` or are random letters."""
    return st.recursive(
        SCALARS,
        lambda inner: st.lists(inner, max_size=4)
        | st.dictionaries(st.sampled_from(keys) | st.text(string.ascii_letters, max_size=6),
                          inner, max_size=5),
        max_leaves=25)


DOCS = _documents(KEYS)


def _yaml(doc) -> str:
    import yaml

    return yaml.safe_dump(doc, allow_unicode=True)


def _load(text: str):
    try:
        return parse_scenario(text)
    except ScenarioError as e:
        msg = str(e)
        assert msg and "\n" not in msg, repr(msg)
        return None


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(DOCS)
def test_random_documents_load_or_fail_in_one_line(doc):
    """500 random documents (wrong types, out-of-range values, unknown and
    misspelt keys, deep nesting, huge numbers, NaN/inf): a Scenario or a
    one-line ScenarioError, nothing else."""
    s = _load(_yaml({"model": "reduced", "profile": "paper", **doc} if isinstance(doc, dict)
                    else doc))
    assert s is None or isinstance(s, Scenario)


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=64))
def test_random_bytes_files_fail_in_one_line(tmp_path_factory, data):
    """Arbitrary bytes in a scenario file (non-UTF-8 among them): loaded or a
    one-line ScenarioError."""
    path = tmp_path_factory.mktemp("fuzz") / "s.yaml"
    path.write_bytes(data)
    try:
        load_scenario(path)
    except ScenarioError as e:
        assert "\n" not in str(e)


def test_did_you_mean():
    """A misspelt key names the key it probably meant, with its path."""
    with pytest.raises(ScenarioError) as e:
        parse_scenario("walk: {step_lenght: 0.03}")
    assert "'walk.step_lenght' (did you mean 'walk.step_length'?)" in str(e.value)


def test_long_runs_need_the_allowance():
    """A duration over the limit is refused unless allowed (the CLI's --long-run)."""
    text = f"duration: {10 * MAX_DURATION_S}"
    with pytest.raises(ScenarioError, match="--long-run"):
        parse_scenario(text)
    assert parse_scenario(text, allow_long=True).duration == 10 * MAX_DURATION_S


SWEEP_KEYS = ["base", "duration", "overrides", "grid", "runs", "record", "plots", "retries",
              "allow_long", "description", "load.mass_kg", "floor.slope_deg",
              "walk.step_length", "random_seed", "floor.kind", "load", "sensors.fsr.bias",
              "bogus.path", "grdi"]
SWEEP_DOCS = _documents(SWEEP_KEYS)


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(SWEEP_DOCS)
def test_random_sweep_documents_load_or_fail_in_one_line(doc):
    """500 random sweep documents (a bundled base, then random axes, overrides
    and options of any type): a Sweep whose runs are all valid scenarios, or a
    one-line SweepError, nothing else."""
    from cartpush_drake.sweep import Sweep, SweepError, parse_sweep

    body = {"base": "fig4_model_validation", **doc} if isinstance(doc, dict) else doc
    try:
        sweep = parse_sweep(_yaml(body))
        items = sweep.scenarios()
    except SweepError as e:
        assert str(e) and "\n" not in str(e), repr(str(e))
        return
    assert isinstance(sweep, Sweep) and all(isinstance(s, Scenario) for _, s in items)
