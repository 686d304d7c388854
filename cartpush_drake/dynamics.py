"""The reduced model of the paper: push force, ZMP and the cart-table LTI.

Axes: x forward (sagittal), y left (lateral), z up; SI units throughout.
Symbols: ``M_c`` robot mass [kg], ``Z_c`` CoM height [m], ``m_o`` load on the
cart [kg], ``mu`` rolling-friction coefficient [-], ``g`` gravity [m/s²].

The paper (Hawley & Suleiman, eq. 2–4) puts the push at the CoM height. The
general form, with the push acting at a lever arm ``z_h`` (the hand height),
is kept as a parameter: a multibody experiment found the ZMP shift follows the
hand height. ``lever_arm=None`` means the paper's form (``z_h = Z_c``);
:class:`LeverArmConfig` is how a scenario chooses it.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

GRAVITY = 9.81  # [m/s²]

#: The lever-arm sources a :class:`LeverArmConfig` may name.
LEVER_ARM_SOURCES = ("com_height", "hand_height", "value")


@dc.dataclass
class LeverArmConfig:
    """Where the push acts above the ZMP plane: the lever arm ``z_h`` of eq. (4).

    Args:
        source: ``"com_height"`` (Z_c, the paper's form), ``"hand_height"``
            (the hands: for the controller the robot's nominal hand height at
            its arm pose, for the observer the measured one, for the reduced
            plant invalid), or ``"value"`` (``value``).
        value: the lever arm with ``source: value`` [m].
    """

    source: str = "com_height"
    value: float = 0.0  # [m]

    def validate(self, where: str) -> None:
        """Raise ValueError naming the field ``where`` on a bad choice."""
        if self.source not in LEVER_ARM_SOURCES:
            raise ValueError(f"{where}.source must be one of {'|'.join(LEVER_ARM_SOURCES)}, "
                             f"got {self.source!r}")
        if self.source == "value" and not self.value > 0:
            raise ValueError(f"{where}.value must be > 0 m with source: value, "
                             f"got {self.value}")

    def height(self) -> float | None:
        """The lever arm for the functions below [m]: None for Z_c.

        Raises:
            ValueError: for ``hand_height``, which only a diagram factory or
                a measured input can resolve.
        """
        if self.source == "com_height":
            return None
        if self.source == "value":
            return self.value
        raise ValueError("a hand-height lever arm must be resolved to a value first")


def push_force(
    m_load: float,
    xdd: float | np.ndarray,
    mu: float,
    *,
    g: float = GRAVITY,
    m_cart: float = 0.0,
    slope_rad: float = 0.0,
) -> float | np.ndarray:
    """Horizontal push the cart exerts on the robot [N] (paper eq. 2, Fig. 2).

    ``F = m (ẍ + mu g cos θ + g sin θ)`` with ``m = m_load + m_cart``. The paper's
    form is ``m_cart = 0, θ = 0``: ``F = m_o ẍ + mu m_o g``.

    Args:
        m_load: load on the cart [kg].
        xdd: cart (= CoM) acceleration along the cart axis [m/s²].
        mu: rolling-friction coefficient [-].
        g: gravity [m/s²].
        m_cart: the cart's own mass, if the model should carry it [kg].
        slope_rad: slope angle, positive uphill in the walking direction [rad].
    """
    m = m_load + m_cart
    return m * (xdd + mu * g * math.cos(slope_rad) + g * math.sin(slope_rad))


def mass_from_force(
    force: float,
    xdd: float,
    mu: float,
    *,
    g: float = GRAVITY,
    slope_rad: float = 0.0,
) -> float:
    """Load mass from the push (paper eq. 3): ``m = F / (mu g cos θ + g sin θ + ẍ)`` [kg]."""
    return force / (mu * g * math.cos(slope_rad) + g * math.sin(slope_rad) + xdd)


def effective_height(
    z_c: float, m_c: float, m_load: float, lever_arm: float | None = None
) -> float:
    """Height of the sagittal cart-table model with the load [m].

    ``Z_eff = Z_c + z_h m_o / M_c``; with the paper's ``z_h = Z_c`` this is
    ``(m_o + M_c) Z_c / M_c`` (the factor of ẍ in eq. 4).
    """
    z_h = z_c if lever_arm is None else lever_arm
    return z_c + z_h * m_load / m_c


def zmp_offset(
    m_load: float,
    mu: float,
    m_c: float,
    z_c: float,
    lever_arm: float | None = None,
    *,
    slope_rad: float = 0.0,
    m_cart: float = 0.0,
) -> float:
    """Magnitude of the static sagittal ZMP shift the friction (and a slope) causes [m].

    Level ground: ``mu m_o z_h / M_c`` (paper: ``mu m_o Z_c / M_c``). The ZMP
    moves *back* by this amount; the controller adds it to the reference
    (eq. 5, 9).

    On a uniform slope θ (the robot and the cart on it; every quantity in the
    slope's frame, gravity ``g (−sin θ, 0, −cos θ)``) the cart-table ZMP is
    ``p = x − z (ẍ + g sin θ)/(g cos θ) − z_h F/(M_c g cos θ)`` with the push
    ``F = m (ẍ + mu g cos θ + g sin θ)``; its static part adds

        ``Z_c tan θ + (m_o + m_cart) z_h tan θ / M_c``

    to the level value: the CoM leans uphill by ``Z_c tan θ`` ahead of the ZMP
    (22.7 mm at 5°, Z_c = 0.26 m), and the load and the cart need
    ``m g sin θ`` more push, i.e. ``(mu cos θ + sin θ)`` instead of ``mu``
    (``mu cos θ / cos θ = mu``: the friction term is the level one). θ = 0
    returns the level value unchanged. The ``1/cos θ`` of the ẍ term (0.4 %
    at 5°) is not in the preview model.

    Args:
        m_load: the load m_o [kg].
        mu: rolling-friction coefficient [-].
        m_c: robot mass M_c [kg].
        z_c: CoM height Z_c [m].
        lever_arm: the push's height z_h [m] (None: Z_c).
        slope_rad: the uniform slope θ under robot and cart, uphill > 0 [rad].
        m_cart: the cart's own mass in the slope term (its weight along the
            slope is known; its rolling drag stays in the no-load offset, as
            on level ground) [kg].
    """
    z_h = z_c if lever_arm is None else lever_arm
    off = mu * m_load * z_h / m_c
    if slope_rad == 0.0:
        return off
    t = math.tan(slope_rad)
    return off + z_c * t + (m_load + m_cart) * z_h * t / m_c


def zmp_x(
    x_c: float | np.ndarray,
    xdd: float | np.ndarray,
    *,
    m_load: float,
    m_c: float,
    z_c: float,
    mu: float,
    g: float = GRAVITY,
    lever_arm: float | None = None,
    m_cart: float = 0.0,
    slope_rad: float = 0.0,
) -> float | np.ndarray:
    """Sagittal ZMP of the robot pushing the cart [m] (paper eq. 4).

    General form ``x_zmp = x_c − Z_c/g ẍ − z_h F/(M_c g)`` with ``F`` from
    :func:`push_force`; with the paper's defaults this is exactly
    ``x_c − (m_o+M_c) Z_c/(M_c g) ẍ − mu m_o Z_c/M_c``. ``slope_rad`` is the
    cart's slope only (the robot on level ground, as on the ``slope`` ramp);
    a robot on the slope too is :func:`zmp_offset`'s case.
    """
    z_h = z_c if lever_arm is None else lever_arm
    force = push_force(m_load, xdd, mu, g=g, m_cart=m_cart, slope_rad=slope_rad)
    return x_c - z_c / g * xdd - z_h * force / (m_c * g)


def zmp_y(y_c, ydd, *, z_c: float, g: float = GRAVITY):
    """Lateral ZMP [m] (eq. 4): ``y_c − Z_c/g ÿ``; the cart does not act on y."""
    return y_c - z_c / g * ydd


def observed_force(
    x_c, x_zmp, xdd, *, m_c: float, z_c: float, g: float = GRAVITY, lever_arm=None,
    slope_rad: float = 0.0,
):
    """Push from a moment balance about the ZMP [N] (inverse of :func:`zmp_x`).

    ``F = M_c [g (x_c − x_zmp) − Z_c ẍ] / z_h``; on a uniform slope θ under the
    robot (slope frame, gravity ``g (−sin θ, 0, −cos θ)``)
    ``F = M_c [g cos θ (x_c − x_zmp) − Z_c (ẍ + g sin θ)] / z_h``.
    """
    z_h = z_c if lever_arm is None else lever_arm
    if slope_rad != 0.0:
        return m_c * (g * math.cos(slope_rad) * (x_c - x_zmp)
                      - z_c * (xdd + g * math.sin(slope_rad))) / z_h
    return m_c * (g * (x_c - x_zmp) - z_c * xdd) / z_h


def cart_table_matrices(
    period: float, z_eff: float, g: float = GRAVITY
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact ZOH cart-table model of one axis (eq. 6–7).

    State ``[x, ẋ, ẍ]``, input jerk [m/s³], output ZMP ``c X`` with
    ``c = [1, 0, −z_eff/g]``.

    Returns:
        ``(A, b, c)`` with shapes (3, 3), (3, 1), (1, 3).
    """
    T = period
    A = np.array([[1.0, T, T * T / 2.0], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
    b = np.array([[T**3 / 6.0], [T * T / 2.0], [T]])
    c = np.array([[1.0, 0.0, -z_eff / g]])
    return A, b, c
