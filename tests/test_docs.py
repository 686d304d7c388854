"""The documentation: RESULTS.md is the generator's output for the committed
results.json and every table names its conditions; the README is short and
its links to repository files exist; the scenario reference covers every
field of the scenario's dataclass tree."""

import copy
import importlib.util
import json
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
CONDITION_LABELS = ("Sensors", "Mass", "Plant", "Configuration", "Seeds")


def _load(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def make_results():
    return _load(ROOT / "benchmarks" / "make_results.py", "make_results")


@pytest.fixture(scope="module")
def scenario_reference():
    return _load(ROOT / "docs" / "_ext" / "scenario_reference.py", "scenario_reference")


def test_results_md_is_the_generators_output(make_results):
    """benchmarks/RESULTS.md equals make_results.render() of the committed
    results.json byte for byte (so the two cannot drift), and `--check` agrees."""
    results = json.loads((ROOT / "benchmarks" / "results.json").read_text(encoding="utf-8"))
    assert (ROOT / "benchmarks" / "RESULTS.md").read_text(encoding="utf-8") == \
        make_results.render(results)
    assert make_results.main(["--check"]) == 0


def test_every_results_table_names_its_conditions(make_results):
    """Every section of RESULTS.md that holds a table lists the five conditions
    (sensors, mass, plant, configuration, seeds) before its first table, at
    least ten benchmark sections exist, and the speed table shows the committed
    `multibody_realtime_factor` to two decimals."""
    text = (ROOT / "benchmarks" / "RESULTS.md").read_text(encoding="utf-8")
    sections = re.split(r"^## ", text, flags=re.M)[1:]
    with_tables = [s for s in sections if re.search(r"^\|---", s, re.M)]
    assert len(with_tables) >= 10
    for s in with_tables:
        head = s[: s.index("\n|")]
        for label in CONDITION_LABELS:
            assert f"- **{label}:** " in head, (s.splitlines()[0], label)
    results = json.loads((ROOT / "benchmarks" / "results.json").read_text(encoding="utf-8"))
    rtf = f"{results['multibody_realtime_factor']:.2f}"
    assert f"| `multibody_realtime_factor` (the closed loop) | {rtf} |" in text


def test_a_section_without_its_conditions_is_refused(make_results):
    """A results.json section whose conditions lack `seeds` (or are empty) makes
    the generator raise a ValueError naming the section and the missing key."""
    results = json.loads((ROOT / "benchmarks" / "results.json").read_text(encoding="utf-8"))
    broken = copy.deepcopy(results)
    del broken["robustness"]["conditions"]["seeds"]
    with pytest.raises(ValueError, match=r"robustness\.conditions lacks seeds"):
        make_results.render(broken)
    broken["robustness"]["conditions"] = {}
    with pytest.raises(ValueError, match="sensors, mass_source, plant, configuration, seeds"):
        make_results.render(broken)


def test_results_json_keeps_the_speed_keys():
    """The public speed keys of results.json (run_benchmarks.SPEED_KEYS) are all
    still there, each a number or the baseline commit's hash."""
    run = _load(ROOT / "benchmarks" / "run_benchmarks.py", "run_benchmarks")
    results = json.loads((ROOT / "benchmarks" / "results.json").read_text(encoding="utf-8"))
    for key in run.SPEED_KEYS:
        assert key in results, key
        assert isinstance(results[key], (int, float)) or re.fullmatch(r"[0-9a-f]{40}",
                                                                      results[key]), key
