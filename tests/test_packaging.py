"""A non-editable install works: the wheel carries the code, ``models/`` and ``diagrams/``.

How the proof is made (once per module, ~10 s plus one reduced run):

* The wheel is built with ``pip wheel . --no-deps -w TMP/wheel`` run in a pristine copy
  of the checkout (everything but ``.git``, ``.venv``, ``build/``, ``*.egg-info``,
  caches and outputs). Not the checkout itself: setuptools never empties ``build/lib``,
  so a module renamed or removed since the last build would still be packed into the
  wheel and hide a broken import; and the build leaves the working tree untouched.
* The wheel is installed with ``pip install --no-deps --target TMP/site``. A fresh
  ``venv --system-site-packages`` would not help: ``.venv`` is itself a venv and drake,
  numpy and matplotlib live in ITS site-packages, which a new venv does not see.
* Every run is ``sys.executable`` (this venv, so drake is there) with
  ``PYTHONPATH=TMP/site`` and a working directory outside the checkout. ``PYTHONPATH``
  comes before site-packages, and the editable install's finder is the last entry of
  ``sys.meta_path``, so ``cartpush_drake`` is the wheel's copy; the tests assert that
  (``cartpush_drake.__file__``, ``MODELS_DIR`` and ``DIAGRAMS_DIR`` under TMP/site)
  rather than assume it.
"""

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
#: What the copy of the checkout leaves out (VCS, venvs, build artefacts, caches).
_NOT_COPIED = shutil.ignore_patterns(".git", ".venv", "venv", "build", "dist", "*.egg-info",
                                     "outputs", "__pycache__", "*.pyc", ".pytest_cache",
                                     ".ruff_cache", ".ipynb_checkpoints")
#: Where the wheel puts the repository's top-level data folders.
_DATA = {"models": "cartpush_drake/data/models", "diagrams": "cartpush_drake/data/diagrams"}
#: The reduced scenario the install is run on.
SCENARIO = "fig4_model_validation"


def _run(cmd, *, env, cwd, timeout=300):
    r = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{cmd} -> {r.returncode}\n{r.stdout}\n{r.stderr}"
    return r


def _files(root: Path):
    """Files under ``root`` as POSIX paths relative to it, without bytecode caches."""
    return {p.relative_to(root).as_posix() for p in root.rglob("*")
            if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"}


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """Builds the wheel, installs it into TMP/site; returns a dict of the paths and env."""
    tmp = tmp_path_factory.mktemp("packaging")
    src, wheel_dir, site, outside = tmp / "src", tmp / "wheel", tmp / "site", tmp / "outside"
    shutil.copytree(REPO_ROOT, src, ignore=_NOT_COPIED)
    outside.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    _run([sys.executable, "-m", "pip", "wheel", ".", "--no-deps", "-w", str(wheel_dir)],
         env=env, cwd=src)
    (wheel,) = wheel_dir.glob("cartpush_drake-*.whl")
    _run([sys.executable, "-m", "pip", "install", "--no-deps", "--no-index", "--target",
          str(site), str(wheel)], env=env, cwd=outside)
    run_env = dict(env, PYTHONPATH=str(site), PYTHONNOUSERSITE="1", MPLBACKEND="Agg")
    return {"wheel": wheel, "site": site, "outside": outside, "env": run_env}


def _py(installed, *args, timeout=300):
    """Runs ``python *args`` against the installed wheel, from outside the checkout."""
    return _run([sys.executable, *args], env=installed["env"], cwd=installed["outside"],
                timeout=timeout)


def test_wheel_carries_every_module_and_data_file(installed):
    """The wheel holds every module of the checkout's package (so a subpackage missing
    from ``[tool.setuptools] packages`` fails here) and every file of ``models/`` and
    ``diagrams/`` under ``cartpush_drake/data/``, and nothing at the top level but the
    package and its dist-info."""
    names = set(zipfile.ZipFile(installed["wheel"]).namelist())
    modules = {f"cartpush_drake/{f}" for f in _files(REPO_ROOT / "cartpush_drake")
               if f.endswith(".py")}
    missing = sorted(modules - names)
    assert not missing, f"not in the wheel (list the subpackage in pyproject.toml): {missing}"
    for folder, dest in _DATA.items():
        expected = {f"{dest}/{f}" for f in _files(REPO_ROOT / folder)}
        assert expected, folder
        assert expected <= names, sorted(expected - names)
        assert {n for n in names if n.startswith(dest + "/")} == expected
    assert f"{_DATA['models']}/nao/nao.urdf" in names
    assert f"{_DATA['diagrams']}/{SCENARIO}.yaml" in names
    others = {n.split("/")[0] for n in names} - {"cartpush_drake"}
    assert len(others) == 1 and others.pop().endswith(".dist-info"), others
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]


def test_installed_copy_is_imported_and_finds_its_data(installed):
    """Outside the checkout, ``import cartpush_drake`` is the wheel's copy (not the
    editable install) and ``MODELS_DIR``/``DIAGRAMS_DIR`` are its packaged folders,
    holding the NAO URDF and the scenario files."""
    code = ("import json, cartpush_drake as c; print(json.dumps({'file': c.__file__, "
            "'models': str(c.MODELS_DIR), 'diagrams': str(c.DIAGRAMS_DIR)}))")
    d = json.loads(_py(installed, "-c", code).stdout)
    site = installed["site"].resolve()
    for key in ("file", "models", "diagrams"):
        assert Path(d[key]).resolve().is_relative_to(site), (key, d[key])
    assert (Path(d["models"]) / "nao" / "nao.urdf").is_file()
    assert (Path(d["diagrams"]) / f"{SCENARIO}.yaml").is_file()
    assert Path(d["models"]) == site / _DATA["models"]
    assert Path(d["diagrams"]) == site / _DATA["diagrams"]


def test_python_m_help(installed):
    """``python -m cartpush_drake --help`` exits 0 and lists the subcommands."""
    out = _py(installed, "-m", "cartpush_drake", "--help").stdout
    assert "simulate" in out and "usage:" in out


def test_python_m_simulate_reduced_scenario(installed, tmp_path):
    """``python -m cartpush_drake simulate fig4_model_validation --out DIR`` (the
    packaged scenario by its name), run from outside the checkout, writes
    ``metrics.json`` with ``"model": "reduced"``."""
    diagrams = Path(_py(installed, "-c",
                        "import cartpush_drake; print(cartpush_drake.DIAGRAMS_DIR)")
                    .stdout.strip())
    assert diagrams.resolve().is_relative_to(installed["site"].resolve()), diagrams
    out = tmp_path / "fig4"
    _py(installed, "-m", "cartpush_drake", "simulate", SCENARIO, "--out", str(out))
    m = json.loads((out / "metrics.json").read_text())
    assert m["model"] == "reduced"
    assert m["scenario"] == SCENARIO


def test_console_script_from_the_wheel(installed, tmp_path):
    """The wheel's ``cartpush-drake`` console script (installed beside the
    package) runs ``simulate fig4_model_validation --out DIR`` from outside the
    checkout with the wheel's package and scenarios."""
    script = installed["site"] / "bin" / "cartpush-drake"
    assert script.is_file()
    out = tmp_path / "fig4"
    _run([str(script), "simulate", SCENARIO, "--out", str(out)], env=installed["env"],
         cwd=installed["outside"])
    m = json.loads((out / "metrics.json").read_text())
    assert m["model"] == "reduced" and m["scenario"] == SCENARIO
