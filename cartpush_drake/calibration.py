"""Calibration files: what the estimator needs from a walk with the empty cart.

``cartpush-drake calibrate SCENARIO --out calib.json`` writes one (see
:mod:`cartpush_drake.studies.calibrate`); a scenario points at it with
``estimator.calibration_file`` and the estimator then knows the empty-cart
push from the start, so it estimates the absolute load from its first steps
(a cart that starts loaded).
"""

from __future__ import annotations

import dataclasses as dc
import json
import math
from pathlib import Path

#: The file's format version.
CALIBRATION_VERSION = 1


@dc.dataclass
class Calibration:
    """An empty-cart calibration.

    Args:
        baseline_force_N: the mean push the observer reads with the empty cart
            over whole steps (cart friction and sensor bias) [N].
        baseline_acc_mps2: the mean measured CoM acceleration x over the same
            steps (accelerometer and tilt bias) [m/s²].
        zmp_offset_x_m: the mean local ZMP deviation x with the empty cart [m]
            (the no-load offset the metrics compare against).
        friction_coefficient: the mu the estimator uses with this file [-]
            (replaces the scenario's ``estimator.friction_coefficient``).
        fsr_tare_offsets_N: the in-air FSR tare's offsets at the end [N] (8,
            empty without a tare).
        steps: whole steps averaged [-].
        scenario: the scenario that was walked.
        random_seed: the simulated walk's ``random_seed`` (sensor noise, the
            plant's draws); a run with this seed would see the calibration's
            own noise (None: not recorded, a real robot's file).
    """

    baseline_force_N: float
    baseline_acc_mps2: float
    zmp_offset_x_m: float
    friction_coefficient: float
    fsr_tare_offsets_N: list[float] = dc.field(default_factory=list)
    steps: int = 0
    scenario: str = ""
    random_seed: int | None = None

    def to_json(self) -> dict:
        """The file's content."""
        return {"version": CALIBRATION_VERSION, **dc.asdict(self)}


def read_calibration(path: str | Path) -> Calibration:
    """Reads a calibration file.

    Raises:
        ValueError: a missing or unreadable file, or one without the fields
            (a one-line message naming the file).
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except OSError as e:
        raise ValueError(f"calibration file {path}: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise ValueError(f"calibration file {path}: not JSON ({e.msg})") from None
    if not isinstance(data, dict) or data.get("version") != CALIBRATION_VERSION:
        raise ValueError(f"calibration file {path}: not a version-{CALIBRATION_VERSION} "
                         "calibration (write one with `cartpush-drake calibrate`)")
    fields = {f.name for f in dc.fields(Calibration)}
    try:
        cal = Calibration(**{k: v for k, v in data.items() if k in fields})
    except TypeError as e:
        raise ValueError(f"calibration file {path}: {e}") from None
    for name in ("baseline_force_N", "baseline_acc_mps2", "friction_coefficient"):
        v = getattr(cal, name)
        if not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"calibration file {path}: {name} must be a number")
    return cal


def fitted_mu(identify_mu_json: str | Path, floor: str) -> float:
    """The mu that ``cartpush-drake study identify-mu`` fitted for ``floor``.

    Raises:
        ValueError: the file is not an identify-mu result or has no fit for
            that floor (one line).
    """
    path = Path(identify_mu_json)
    try:
        data = json.loads(path.read_text())
        return float(data["floors"][floor]["mu_fit"])
    except OSError as e:
        raise ValueError(f"{path}: {e.strerror}") from None
    except (ValueError, KeyError, TypeError):
        raise ValueError(f"{path}: no identify-mu fit for the floor {floor!r}") from None
