"""The notebooks are committed without outputs and their code runs (no Jupyter needed)."""

import json

import matplotlib
import pytest

from cartpush_drake import REPO_ROOT

matplotlib.use("Agg")
NOTEBOOKS = sorted((REPO_ROOT / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_and_has_no_outputs(path):
    """Every code cell executes in order; no cell carries stored outputs."""
    nb = json.loads(path.read_text())
    namespace = {"__name__": "__notebook__"}
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        assert cell.get("outputs", []) == [] and cell.get("execution_count") is None
        exec(compile("".join(cell["source"]), f"{path.name}", "exec"), namespace)
    assert "runs" in namespace or "result" in namespace  # the notebook computed something
