"""Golden test: every bundled scenario resolves to the values recorded in
``tests/data/resolved_scenarios/`` (a default or a preset that drifts fails
here). Regenerate after an intended change with
``PYTHONPATH=. python tests/regen_resolved.py`` and review the diff."""

import re

import pytest
from regen_resolved import GOLDEN_DIR, golden_name, resolved_text

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.scenario import bundled_scenarios

FILES = bundled_scenarios()


@pytest.mark.parametrize("path", FILES, ids=[golden_name(f)[:-5] for f in FILES])
def test_resolved_scenario_is_the_golden_one(path):
    """The resolved dump of the scenario equals its golden file, line by line."""
    golden = GOLDEN_DIR / golden_name(path)
    assert golden.is_file(), f"no golden file {golden.name}: run tests/regen_resolved.py"
    assert resolved_text(path).splitlines() == golden.read_text(encoding="utf-8").splitlines()


def test_every_golden_file_has_its_scenario():
    """No golden file is left over from a removed scenario."""
    assert {p.name for p in GOLDEN_DIR.glob("*.yaml")} == {golden_name(f) for f in FILES}


def _content_lines(path):
    lines = (re.sub(r"\s+#.*$", "", line).rstrip() for line in
             path.read_text(encoding="utf-8").splitlines())
    return [line for line in lines if line.strip() and not line.lstrip().startswith("#")]


def test_no_block_of_five_lines_is_repeated_in_three_files():
    """Scenario files compose through base: and presets: no 5 consecutive
    non-comment lines appear verbatim in 3 or more files of diagrams/**/*.yaml."""
    seen: dict[tuple, set] = {}
    for path in DIAGRAMS_DIR.rglob("*.yaml"):
        lines = _content_lines(path)
        for i in range(len(lines) - 4):
            seen.setdefault(tuple(lines[i:i + 5]), set()).add(path.name)
    repeated = {block: files for block, files in seen.items() if len(files) >= 3}
    assert not repeated, f"repeated blocks: {list(repeated.items())[:2]}"
