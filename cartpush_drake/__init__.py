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
#: The project's own robot and cart models.
MODELS_DIR = REPO_ROOT / "models"
#: The scenario files.
DIAGRAMS_DIR = REPO_ROOT / "diagrams"
