"""cartpush_drake: a NAO humanoid pushing a wheeled cart with an unknown load, on Drake.

Implements Hawley & Suleiman, "Control Strategy and Implementation for a Humanoid
Robot Pushing a Heavy Load on a Rolling Cart": a force observer (FSR + IMU), a
mass estimator, a gain scheduler over precomputed preview gains and a ZMP
preview controller whose model carries the load and the rolling friction.
"""

from pathlib import Path

__version__ = "0.1.0"

#: Repository root (the package is installed editable, `pip install -e .`).
REPO_ROOT = Path(__file__).resolve().parent.parent


def _data_dir(name: str) -> Path:
    """``name`` (``models``, ``diagrams``): the copy a wheel carries, else the checkout's.

    A wheel install has them as ``cartpush_drake/data/<name>`` (pyproject.toml maps the
    repository's top-level folders there); a checkout or an editable install has no
    ``cartpush_drake/data`` and uses ``REPO_ROOT / name``.
    """
    packaged = Path(__file__).resolve().parent / "data" / name
    return packaged if packaged.is_dir() else REPO_ROOT / name


#: The project's own robot and cart models.
MODELS_DIR = _data_dir("models")
#: The scenario files.
DIAGRAMS_DIR = _data_dir("diagrams")
