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


def test_speed_rows_of_the_replay_and_python_ticks_go_into_the_speed_table(make_results):
    """results_sections.add_speed_rows puts the walking replay's 3 rows right
    after `closed_loop_over_plant_only` and the Python-per-tick rows (total,
    calls, then the systems by decreasing time, six a row: 7 systems make 2
    rows) after `closed_loop_over_plant_only_without_python`; a second call
    replaces them (same row count), and the rendered table shows the values."""
    sections = _load(ROOT / "benchmarks" / "results_sections.py", "results_sections")
    results = json.loads((ROOT / "benchmarks" / "results.json").read_text(encoding="utf-8"))
    table = next(b["keys_table"] for b in results["speed"]["blocks"] if "keys_table" in b)
    added = ("walking_replay_", "closed_loop_over_walking_replay", "tick_python_")
    n0 = sum(1 for r in table if not r["keys"][0].startswith(added))  # the rows before any
    speed = {"walking_replay_realtime_factor": 3.5, "closed_loop_over_walking_replay": 0.61,
             "walking_replay_state_error": 2.5e-13, "tick_python_us_total": 2800.0,
             "tick_python_calls": 44.0, "tick_python_overhead_us": 24.0,
             **{f"tick_python_us_s{i}": 100.0 * i for i in range(1, 8)}}
    for _ in range(2):
        sections.add_speed_rows(results["speed"], speed)
        assert len(table) == n0 + 3 + 2 + 2
    keys = [r["keys"] for r in table]
    i = keys.index(["closed_loop_over_plant_only"])
    assert keys[i + 1:i + 4] == [["walking_replay_realtime_factor"],
                                 ["closed_loop_over_walking_replay"],
                                 ["walking_replay_state_error"]]
    j = keys.index(["closed_loop_over_plant_only_without_python"])
    assert keys[j + 1:j + 5] == [
        ["tick_python_us_total"], ["tick_python_calls", "tick_python_overhead_us"],
        [f"tick_python_us_s{i}" for i in range(7, 1, -1)], ["tick_python_us_s1"]]
    text = make_results.render({**results, **speed})
    assert "| `closed_loop_over_walking_replay` | **0.61** |" in text
    assert "| 700 µs / 600 µs / 500 µs / 400 µs / 300 µs / 200 µs |" in text
    assert "| 2.5e-13 |" in text


def test_readme_is_short_and_its_repository_links_exist():
    """README.md has at most 150 lines, and every Markdown link or image of it
    that points into the repository (not http(s), not an anchor) names a file or
    folder that exists; it links RESULTS, the docs and the NAO model's README."""
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 150
    targets = re.findall(r"\]\(([^)\s]+)\)", text)
    local = [t.split("#")[0] for t in targets
             if not re.match(r"[a-z]+://", t) and not t.startswith("#")]
    assert len(local) >= 10
    missing = [t for t in local if not (ROOT / t).exists()]
    assert missing == []
    for needed in ("benchmarks/RESULTS.md", "docs/index.md", "models/nao/README.md"):
        assert needed in local, needed


def test_readme_figures_name_their_conditions():
    """Every picture of the README is introduced, in the paragraph before it, by
    its sensors, mass source and plant (the words 'sensors', 'mass' and 'model'
    or 'plant' in bold)."""
    text = README.read_text(encoding="utf-8")
    paragraphs = text.split("\n\n")
    images = [i for i, p in enumerate(paragraphs) if p.lstrip().startswith("![")]
    assert len(images) >= 1
    for i in images:
        bold = " ".join(re.findall(r"\*\*(.+?)\*\*", paragraphs[i - 1], re.S))
        assert "sensors" in bold and "mass" in bold, paragraphs[i - 1]
        assert "model" in bold or "plant" in bold, paragraphs[i - 1]


def test_scenario_reference_covers_every_field(scenario_reference):
    """The generated scenario reference has one row per leaf field of the
    Scenario dataclass tree (walked here independently with dataclasses.fields),
    each with a non-empty description, and shows the defaults of two known keys
    (`duration` 16.0 s; Drake's `MultibodyPlantConfig` as `multibody.plant`
    with its 2 ms `time_step`)."""
    import dataclasses as dc
    import typing

    def paths(cls, prefix=""):
        hints = typing.get_type_hints(cls)
        for f in dc.fields(cls):
            tp, path = hints[f.name], f"{prefix}{f.name}"
            args = typing.get_args(tp)
            if dc.is_dataclass(tp):
                yield from paths(tp, path + ".")
            elif typing.get_origin(tp) is list and args and dc.is_dataclass(args[0]):
                yield path
                yield from paths(args[0], path + "[].")
            else:
                yield path

    page = scenario_reference.render()
    rows = {m.group(1): m.group(2) for m in
            re.finditer(r"^\| `([^`]+)` \| .*? \| `[^`]*` \| (.*) \|$", page, re.M)}
    expected = list(paths(scenario_reference.scenario_class()))
    assert len(expected) >= 100
    missing = [p for p in expected if p not in rows]
    assert missing == []
    undocumented = [p for p in expected if not rows[p].strip()]
    assert undocumented == []
    assert "| `duration` | `float` | `16.0` |" in page
    assert re.search(r"^\| `multibody.plant` \| `MultibodyPlantConfig` \| "
                     r"`MultibodyPlantConfig\(time_step=0.002,", page, re.M)
