"""Fixtures shared by the test folders; puts tests/ on ``sys.path`` so that the
test modules of every folder can ``import helpers``."""

import sys
from pathlib import Path

_TESTS_DIR = str(Path(__file__).resolve().parent)
if _TESTS_DIR not in sys.path:
    sys.path.insert(0, _TESTS_DIR)

import pytest  # noqa: E402
from helpers import PUSH_N, run_standing_scene  # noqa: E402
from pydrake.multibody.plant import MultibodyPlant  # noqa: E402

from cartpush_drake.robots import nao as nao_model  # noqa: E402


@pytest.fixture(scope="module")
def nao_plant():
    plant = MultibodyPlant(time_step=1e-3)
    nao = nao_model.add_nao(plant)
    plant.Finalize()
    return plant, nao


@pytest.fixture(scope="session")
def pushed():
    """The scene with a constant 2 N push on the cart."""
    return run_standing_scene(PUSH_N)
