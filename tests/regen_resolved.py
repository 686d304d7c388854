"""Regenerate the golden resolved scenarios of ``tests/test_resolved_scenarios.py``.

    PYTHONPATH=. python tests/regen_resolved.py

writes ``tests/data/resolved_scenarios/<name>.yaml``: the ``yaml_dump_typed``
of every bundled scenario as it loads (bases, presets, profile and the
robot-side copies resolved; ``/`` of the name as ``__``, the absolute path
of ``diagrams/`` as ``<diagrams>``). Review the diff before committing it: a
changed default shows there.
"""

from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.scenario import Scenario, bundled_scenarios, load_scenario
from cartpush_drake.yaml_schema import resolve_annotations

GOLDEN_DIR = Path(__file__).parent / "data" / "resolved_scenarios"


def golden_name(path: Path) -> str:
    """The golden file's name of the bundled scenario ``path``."""
    return str(path.relative_to(DIAGRAMS_DIR).with_suffix("")).replace("/", "__") + ".yaml"


def resolved_text(path: Path) -> str:
    """The resolved dump of the scenario file ``path``, machine-independent."""
    resolve_annotations(Scenario)
    text = yaml_dump_typed(load_scenario(path))
    return text.replace(str(DIAGRAMS_DIR.resolve()), "<diagrams>")


def main() -> None:
    """Write every bundled scenario's resolved dump into :data:`GOLDEN_DIR`."""
    GOLDEN_DIR.mkdir(parents=True, exist_ok=True)
    for old in GOLDEN_DIR.glob("*.yaml"):
        old.unlink()
    for path in bundled_scenarios():
        (GOLDEN_DIR / golden_name(path)).write_text(resolved_text(path), encoding="utf-8")
    print(f"wrote {len(bundled_scenarios())} files to {GOLDEN_DIR}")


if __name__ == "__main__":
    main()
