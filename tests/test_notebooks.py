"""The notebooks (one per paper figure, and the tutorial) run on a real Jupyter kernel.

Every notebook in ``notebooks/`` is executed with nbclient in a kernel of the
interpreter that runs the tests, with the short settings
(``CARTPUSH_NOTEBOOK_QUICK=1``), matplotlib's Agg backend and its figure files
in a temporary folder (``CARTPUSH_NOTEBOOK_OUT``). ``make notebooks`` runs them
with the full settings.
"""

import sys
import time

import nbformat
import pytest
from jupyter_client.kernelspec import KernelSpec, KernelSpecManager
from jupyter_client.manager import KernelManager
from nbclient import NotebookClient
from traitlets import default

from cartpush_drake import REPO_ROOT

NOTEBOOK_DIR = REPO_ROOT / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))

#: One notebook per paper figure, and the tutorial.
EXPECTED = (
    "fig2_slope", "fig3_identify_mu", "fig4_model_validation", "fig5_load_added",
    "fig6_preview_gains", "fig7_compensation", "fig8_experiment",
    "tutorial_build_your_own_diagram",
)

#: The images (``image/png`` outputs) a notebook must show: its figure's panels
#: (a notebook not listed: at least one).
PANELS = {
    "fig4_model_validation": 2,  # (a, b) global ZMP, (c) local ZMP
    "fig5_load_added": 2,  # local ZMP, estimates
    "fig7_compensation": 3,  # (a) friction only, (b) inertia only, (c) full
    "fig8_experiment": 2,  # local ZMP, estimates
    "tutorial_build_your_own_diagram": 3,  # reduced estimates, carpet events x 2
}

#: Seconds a single cell may run (the quick settings take a few seconds each;
#: the margin is for a loaded machine).
CELL_TIMEOUT = 600


class _ThisInterpreterSpecs(KernelSpecManager):
    """Kernel specs that all start ``ipykernel`` in the interpreter running the
    tests (``sys.executable``), whatever kernel specs the machine has installed
    (a user's own ``python3`` spec may name another Python): the notebooks run
    against the package installed here, on a fresh clone without any setup."""

    def get_kernel_spec(self, kernel_name):
        return KernelSpec(
            argv=[sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
            display_name=f"Python ({sys.executable})", language="python",
            name=kernel_name)


class _ThisInterpreterKernel(KernelManager):
    """A kernel manager that starts the kernel from :class:`_ThisInterpreterSpecs`
    (nbclient creates, owns and shuts it down)."""

    @default("kernel_spec_manager")
    def _kernel_spec_manager_default(self):
        return _ThisInterpreterSpecs()


def _execute(nb, monkeypatch, out_dir):
    """Runs ``nb`` in place on a fresh kernel with the quick settings; returns
    the wall time [s]."""
    monkeypatch.setenv("CARTPUSH_NOTEBOOK_QUICK", "1")
    monkeypatch.setenv("CARTPUSH_NOTEBOOK_OUT", str(out_dir))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    client = NotebookClient(nb, kernel_name="python3", kernel_manager_class=_ThisInterpreterKernel,
                            timeout=CELL_TIMEOUT,
                            resources={"metadata": {"path": str(NOTEBOOK_DIR)}})
    t0 = time.perf_counter()
    client.execute()  # raises CellExecutionError on the first cell that fails
    return time.perf_counter() - t0


def _outputs(nb):
    return [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]


def _code_cells(path):
    return [c for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code"]


def test_every_figure_has_a_notebook():
    """notebooks/ holds a notebook for each paper figure (Fig. 2 to 8) and the
    tutorial (any further notebook is run by the tests below as well)."""
    missing = set(EXPECTED) - {p.stem for p in NOTEBOOKS}
    assert not missing, sorted(missing)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_committed_without_outputs(path):
    """The committed notebook is valid nbformat 4 and no code cell carries an
    output or an execution count."""
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, path.name


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_describes_its_figure_and_reads_quick(path):
    """The notebook opens with a markdown cell (the figure, its scenario or
    study, its conditions), and its first code cell reads QUICK from
    CARTPUSH_NOTEBOOK_QUICK (the short settings are injectable; the default is
    the full figure)."""
    nb = nbformat.read(path, as_version=4)
    assert nb.cells[0].cell_type == "markdown"
    text = nb.cells[0].source
    assert text.startswith("# ") and "Conditions" in text and "QUICK" in text
    first = _code_cells(path)[0].source
    assert 'QUICK = os.environ.get("CARTPUSH_NOTEBOOK_QUICK") == "1"' in first


def test_kernel_is_this_interpreter(monkeypatch, tmp_path):
    """The notebooks' kernel is the Python running the tests, with this
    checkout's cartpush_drake and the Agg backend."""
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import sys, matplotlib, cartpush_drake\n"
        "print(sys.executable); print(matplotlib.get_backend()); "
        "print(cartpush_drake.REPO_ROOT)")])
    _execute(nb, monkeypatch, tmp_path)
    lines = "".join(o.get("text", "") for o in _outputs(nb)).split()
    assert lines[0] == sys.executable
    assert lines[1].lower() == "agg"
    assert lines[2] == str(REPO_ROOT)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_and_shows_its_figure(path, monkeypatch, tmp_path):
    """Every cell runs without an error on a real kernel with the quick settings,
    and the notebook shows its figure: at least one ``image/png`` output per
    panel (:data:`PANELS`; at least one otherwise), and its figure files are
    written under CARTPUSH_NOTEBOOK_OUT."""
    nb = nbformat.read(path, as_version=4)
    wall = _execute(nb, monkeypatch, tmp_path)
    outputs = _outputs(nb)
    errors = [o for o in outputs if o.output_type == "error"]
    assert not errors, [f"{o.ename}: {o.evalue}" for o in errors]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= PANELS.get(path.stem, 1), f"{path.name}: {len(images)} images"
    assert any(tmp_path.rglob("*.png")), "no figure file under CARTPUSH_NOTEBOOK_OUT"
    print(f"{path.name}: {wall:.1f} s")
