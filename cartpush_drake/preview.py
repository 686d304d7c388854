"""Kajita/Katayama ZMP preview-servo gains, from Drake's DARE, and the gain table.

Per axis the cart-table model is ``X = [x, ẋ, ẍ]``, jerk input, ZMP output
``c X`` (:func:`cartpush_drake.dynamics.cart_table_matrices`). The servo uses the
augmented state ``[Σe; X]`` with

    Ã = [[1, cA], [0, A]],  B̃ = [cb; b],  Q = diag(Q_e, Q_x I₃),  R,

``P`` from :func:`pydrake.math.DiscreteAlgebraicRiccatiEquation`,
``K = (R + B̃ᵀPB̃)⁻¹B̃ᵀPÃ = [G_i, G_x]`` and the preview gains
``G_p(1) = −G_i``, ``X̃(1) = −Ã_cᵀPĨ``, ``G_p(j) = (R + B̃ᵀPB̃)⁻¹B̃ᵀX̃(j−1)``,
``X̃(j) = Ã_cᵀX̃(j−1)``. The control law is

    u(k) = −G_i Σ_{i≤k} e(i) − G_x X(k) − Σ_{j=1..N} G_p(j) p_ref(k+j).

The load enters the sagittal output matrix through ``Z_eff`` (paper eq. 4, 7);
the lateral axis keeps ``Z_c``. Gains are stored in the paper's 2-axis layout
(``G_i`` 2×2, ``G_x`` 2×6 in the state order x, ẋ, ẍ, y, ẏ, ÿ, ``G_p`` N×2×2),
which is block-diagonal because the axes decouple.
"""


import dataclasses as dc
import json
import math
from pathlib import Path

import numpy as np
from pydrake.math import DiscreteAlgebraicRiccatiEquation

from cartpush_drake.dynamics import (
    GRAVITY,
    LeverArmConfig,
    cart_table_matrices,
    effective_height,
    zmp_offset,
)


@dc.dataclass
class PreviewConfig:
    """Parameters of the preview controller and its gain table.

    Args:
        period: control period T [s] (the NAO's 10 ms).
        horizon: preview horizon [s]; ``n_preview = round(horizon / period)``.
        com_height: Z_c, the CoM height of the cart-table model [m].
        robot_mass: M_c [kg].
        gravity: g [m/s²].
        Qe: weight on the ZMP error [1/m²].
        Qx: weight on the state increments.
        R: weight on the jerk increments.
        lever_arm: where the push acts in the controller's model (default
            Z_c, the paper's form; ``hand_height`` is the robot's nominal hand
            height, resolved by the multibody diagram factory).
        friction_coefficient: mu used by the controller's friction offset [-].
        table_max_mass_kg: the heaviest load of the gain table [kg] (the
            table: 0 kg to this, 1 kg apart, this included; the scheduler
            clamps a heavier estimate to it). The paper's table ends at 8 kg.
    """

    period: float = 0.01  # [s]
    horizon: float = 1.5  # [s]
    com_height: float = 0.26  # [m]
    robot_mass: float = 5.305  # [kg]
    gravity: float = GRAVITY  # [m/s²]
    Qe: float = 1.0
    Qx: float = 0.0
    R: float = 1e-6
    lever_arm: LeverArmConfig = dc.field(default_factory=LeverArmConfig)
    friction_coefficient: float = 0.07  # [-]
    table_max_mass_kg: float = 8.0  # [kg]

    def validate(self) -> None:
        """Raise ValueError on settings the preview design cannot use."""
        if not (self.period > 0 and self.horizon >= self.period):
            raise ValueError("preview: period > 0, horizon >= period")
        if not (self.com_height > 0 and self.robot_mass > 0):
            raise ValueError("preview: com_height, robot_mass > 0")
        if not (self.R > 0 and self.Qe > 0 and self.Qx >= 0):
            raise ValueError("preview: R > 0, Qe > 0, Qx >= 0")
        if not self.friction_coefficient >= 0:
            raise ValueError("preview.friction_coefficient must be >= 0")
        if not 0 <= self.table_max_mass_kg <= 50:
            raise ValueError(f"preview.table_max_mass_kg must be in [0, 50] kg, "
                             f"got {self.table_max_mass_kg}")
        self.lever_arm.validate("preview.lever_arm")

    @property
    def n_preview(self) -> int:
        return int(round(self.horizon / self.period))

    @property
    def lever(self) -> float | None:
        """The lever arm for :mod:`cartpush_drake.dynamics` (None = Z_c)."""
        return self.lever_arm.height()


@dc.dataclass
class AxisGains:
    """Preview-servo gains of one axis.

    Args:
        z_eff: model height [m].
        Gi: integral gain (scalar).
        Gx: state gain on [x, ẋ, ẍ] (3,).
        Gp: preview gains G_p(1..N) (N,).
        A, b, c: the cart-table model the gains were computed for.
    """

    z_eff: float
    Gi: float
    Gx: np.ndarray
    Gp: np.ndarray
    A: np.ndarray
    b: np.ndarray
    c: np.ndarray


def axis_gains(
    period: float,
    z_eff: float,
    n_preview: int,
    *,
    g: float = GRAVITY,
    Qe: float = 1.0,
    Qx: float = 0.0,
    R: float = 1e-6,
) -> AxisGains:
    """Gains of one axis by the Katayama recursion on Drake's DARE solution."""
    A, b, c = cart_table_matrices(period, z_eff, g)
    At = np.block([[np.eye(1), c @ A], [np.zeros((3, 1)), A]])
    Bt = np.vstack([c @ b, b])
    Q = np.diag([Qe, Qx, Qx, Qx])
    P = DiscreteAlgebraicRiccatiEquation(At, Bt, Q, np.array([[R]]))
    S = np.linalg.inv(R + Bt.T @ P @ Bt)
    K = S @ Bt.T @ P @ At
    Ac = At - Bt @ K
    Gp = np.empty(n_preview)
    Gp[0] = -K[0, 0]
    X = -Ac.T @ P @ np.array([[1.0], [0.0], [0.0], [0.0]])
    for j in range(1, n_preview):
        Gp[j] = (S @ Bt.T @ X)[0, 0]
        X = Ac.T @ X
    return AxisGains(z_eff, float(K[0, 0]), K[0, 1:].copy(), Gp, A, b, c)


@dc.dataclass
class PreviewGains:
    """Gains of both axes for one load mass, with the paper's friction offset.

    Args:
        config: the parameters the gains were computed with.
        mass_kg: the load the controller accounts for [kg].
        x, y: sagittal and lateral gains.
        offset_x: the ZMP reference offset ``mu m z_h / M_c`` [m] (eq. 5, 9).
    """

    config: PreviewConfig
    mass_kg: float
    x: AxisGains
    y: AxisGains
    offset_x: float

    @property
    def Gi(self) -> np.ndarray:
        """Integral gain, 2×2."""
        return np.diag([self.x.Gi, self.y.Gi])

    @property
    def Gx(self) -> np.ndarray:
        """State gain, 2×6, state order (x, ẋ, ẍ, y, ẏ, ÿ)."""
        G = np.zeros((2, 6))
        G[0, :3] = self.x.Gx
        G[1, 3:] = self.y.Gx
        return G

    @property
    def Gp(self) -> np.ndarray:
        """Preview gains, N×2×2."""
        n = len(self.x.Gp)
        G = np.zeros((n, 2, 2))
        G[:, 0, 0] = self.x.Gp
        G[:, 1, 1] = self.y.Gp
        return G

    def to_json_dict(self) -> dict:
        """The public JSON layout of ``cartpush-drake gains --mass M --json``."""
        c = self.config
        return {
            "T": c.period,
            "n_preview": c.n_preview,
            "Zc": c.com_height,
            "Mc": c.robot_mass,
            "g": c.gravity,
            "Qe": c.Qe,
            "Qx": c.Qx,
            "R": c.R,
            "mass_kg": self.mass_kg,
            "Gi": self.Gi.tolist(),
            "Gx": self.Gx.tolist(),
            "Gp": self.Gp.tolist(),
        }


def compute_preview_gains(
    config: PreviewConfig,
    mass_kg: float,
    *,
    friction_mass_kg: float | None = None,
) -> PreviewGains:
    """Gains for a load ``mass_kg`` (inertia) with the friction offset of ``friction_mass_kg``.

    ``friction_mass_kg`` defaults to ``mass_kg``; the paper's Fig. 7 ablations
    compensate only one of the two (inertia: gains; friction: offset).
    """
    if mass_kg < 0.0:
        raise ValueError(f"load mass must be >= 0 kg, got {mass_kg}")
    c = config
    fm = mass_kg if friction_mass_kg is None else friction_mass_kg
    z_eff = effective_height(c.com_height, c.robot_mass, mass_kg, c.lever)
    kw = dict(g=c.gravity, Qe=c.Qe, Qx=c.Qx, R=c.R)
    gx = axis_gains(c.period, z_eff, c.n_preview, **kw)
    gy = axis_gains(c.period, c.com_height, c.n_preview, **kw)
    off = zmp_offset(fm, c.friction_coefficient, c.robot_mass, c.com_height, c.lever)
    return PreviewGains(c, float(mass_kg), gx, gy, off)


def interpolate_gains(a: PreviewGains, b: PreviewGains, s: float) -> PreviewGains:
    """Element-wise linear interpolation ``(1−s) a + s b`` of two gain sets.

    The gains vary smoothly and monotonically with the load (the paper's
    Fig. 6), so this is close to recomputing them at the intermediate mass.
    """

    def lerp(u, v):
        return (1.0 - s) * u + s * v

    def axis(p: AxisGains, q: AxisGains) -> AxisGains:
        z = lerp(p.z_eff, q.z_eff)
        A, b, c = cart_table_matrices(a.config.period, z, a.config.gravity)
        return AxisGains(z, lerp(p.Gi, q.Gi), lerp(p.Gx, q.Gx), lerp(p.Gp, q.Gp), A, b, c)

    return PreviewGains(
        a.config,
        lerp(a.mass_kg, b.mass_kg),
        axis(a.x, b.x),
        axis(a.y, b.y),
        lerp(a.offset_x, b.offset_x),
    )


def default_table_masses(max_mass_kg: float) -> np.ndarray:
    """The masses of a default gain table [kg]: 0, 1, 2, ... up to
    ``max_mass_kg``, which is the last entry even when not a whole number."""
    m = np.arange(0.0, math.floor(max_mass_kg + 1e-9) + 1.0)
    if max_mass_kg - m[-1] > 1e-9:
        m = np.append(m, float(max_mass_kg))
    return m


class GainTable:
    """Preview gains precomputed over a grid of load masses (default 0 kg to the
    config's ``table_max_mass_kg``, 1 kg apart, the last one included).

    Look-ups: ``nearest`` (the paper's choice), ``interpolate`` (linear between
    the two neighbours) or ``recompute`` (solve the DARE for the exact mass).
    Masses outside the table are clamped to its range.
    """

    MODES = ("nearest", "interpolate", "recompute")

    def __init__(self, config: PreviewConfig, masses=None):
        self.config = config
        m = default_table_masses(config.table_max_mass_kg) if masses is None \
            else np.asarray(masses)
        if m.ndim != 1 or len(m) < 1 or np.any(np.diff(m) <= 0) or m[0] < 0:
            raise ValueError("gain-table masses must be increasing and >= 0")
        self.masses = m.astype(float)
        self.entries = [compute_preview_gains(config, float(mi)) for mi in self.masses]

    @property
    def mass_range(self) -> tuple[float, float]:
        return float(self.masses[0]), float(self.masses[-1])

    def clamp(self, mass_kg: float) -> float:
        lo, hi = self.mass_range
        return float(min(max(mass_kg, lo), hi))

    def lookup(self, mass_kg: float, mode: str = "nearest") -> PreviewGains:
        """Gains for ``mass_kg`` [kg] by ``mode`` (see the class docstring)."""
        m = self.clamp(mass_kg)
        if mode == "nearest":
            return self.entries[int(np.argmin(np.abs(self.masses - m)))]
        if mode == "interpolate":
            i = int(np.clip(np.searchsorted(self.masses, m) - 1, 0, len(self.masses) - 2))
            if len(self.masses) == 1:
                return self.entries[0]
            s = (m - self.masses[i]) / (self.masses[i + 1] - self.masses[i])
            return interpolate_gains(self.entries[i], self.entries[i + 1], float(s))
        if mode == "recompute":
            return compute_preview_gains(self.config, m)
        raise ValueError(f"unknown gain look-up mode {mode!r}; use one of {self.MODES}")

    # ---- persistence -------------------------------------------------------
    def save(self, path: str | Path) -> None:
        """Write the table as JSON (parameters, masses and every gain set)."""
        path = Path(path)
        data = {
            "config": dc.asdict(self.config),
            "masses": self.masses.tolist(),
            "entries": [e.to_json_dict() | {"offset_x": e.offset_x} for e in self.entries],
        }
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(json.dumps(data))
        tmp.replace(path)

    @classmethod
    def load(cls, path: str | Path) -> "GainTable":
        """Read a table written by :meth:`save` (no DARE is solved)."""
        data = json.loads(Path(path).read_text())
        fields = dict(data["config"])
        fields["lever_arm"] = LeverArmConfig(**fields.get("lever_arm", {}))
        config = PreviewConfig(**fields)
        self = cls.__new__(cls)
        self.config = config
        self.masses = np.asarray(data["masses"], dtype=float)
        self.entries = []
        for e in data["entries"]:
            Gp = np.asarray(e["Gp"])
            Gx = np.asarray(e["Gx"])
            m = float(e["mass_kg"])
            zx = effective_height(config.com_height, config.robot_mass, m, config.lever)
            ax = AxisGains(
                zx, e["Gi"][0][0], Gx[0, :3], Gp[:, 0, 0],
                *cart_table_matrices(config.period, zx, config.gravity),
            )
            ay = AxisGains(
                config.com_height, e["Gi"][1][1], Gx[1, 3:], Gp[:, 1, 1],
                *cart_table_matrices(config.period, config.com_height, config.gravity),
            )
            self.entries.append(PreviewGains(config, m, ax, ay, float(e["offset_x"])))
        return self
