"""Closed-form inverse kinematics of the NAO legs with the coupled HipYawPitch (turning).

:mod:`cartpush_drake.robots.leg_ik` solves a leg with HipYawPitch held at zero
(sole parallel to the torso, no yaw). To turn, the NAO yaws its feet relative to
the torso with the HipYawPitch joints, whose axes are tilted 45° in the torso's
y-z plane and mirrored between the legs: ``(0, 1, −1)/√2`` on the left,
``(0, 1, 1)/√2`` on the right (``models/nao/make_nao_urdf.py``). One motor drives
both (RHipYawPitch = LHipYawPitch, :data:`cartpush_drake.robots.nao.COUPLED_JOINTS`),
so one angle θ yaws the two legs in opposite directions: θ < 0 opens the feet
in a V (toes out), θ > 0 closes them; it also tilts the legs, which the other five
joints of each leg undo to keep the sole flat.

This is a module of its own (rather than more functions in ``leg_ik``) because
it solves a different chain (six joints, a full sole pose) and its coupling
solver spans both legs, while ``leg_ik`` keeps its θ = 0 contract for the
walking systems that use it; the two agree exactly at zero yaw.

**One leg** (:func:`leg_ik_yaw`), with the sole pose ``(p_TS, R_z(ψ))`` in the
torso frame T (x forward, y left, z up; sole flat, torso upright). The three hip
axes meet at the hip centre and the two ankle axes at the ankle, so the leg is
solved in closed form from the ankle up (no iteration):

1. the ankle is ``FOOT_HEIGHT`` above the sole origin; the hip centre seen
   from the ankle, in the sole frame, ``v = R_z(−ψ) (h − p_A)``, gives the ankle
   roll ``atan2(v_y, v_z)``, the knee (law of cosines on ``|v|``, knee ≥ 0) and the
   ankle pitch (the angle of ``v`` in the leg plane);
2. the hip then has to make the rotation
   ``R_H = R_z(ψ) R_x(−AnkleRoll) R_y(−(AnklePitch + KneePitch))``. With the
   yaw-pitch axis turned onto z by a 45° roll, as in Kofinas, Orfanoudakis and
   Lagoudakis, "Complete analytical forward and inverse kinematics for the NAO
   humanoid robot", J. Intell. Robot. Syst. 77 (2015) 251–264,
   doi:10.1007/s10846-013-0015-4, the hip chain is
   ``R_x(−σπ/4) R_H = R_z(−σθ) R_x(HipRoll − σπ/4) R_y(HipPitch)`` on side
   σ = +1 (left) / −1 (right): a z-x-y Euler decomposition, unique with the
   joint limits (the x angle stays inside ±90°).

For a pure yaw of the leg (thigh and tibia in the plane they have at θ = 0) this
gives ``θ = −σ atan(√2 tan ψ)``, ``HipRoll = σ (π/4 − asin(cos ψ / √2))`` and
``HipPitch = σ atan(sin ψ)``: the hip yaw-pitch turns √2 times the sole yaw for
small yaws. The legs are mirror images: the right leg at ``(x, −y, z)`` with yaw
``−ψ`` has the left leg's angles at ``(x, y, z)``, ``ψ`` with HipRoll and
AnkleRoll negated (the same θ, since mirroring turns one yaw-pitch axis into the
other).

**Both legs** (:func:`legs_ik_coupled`), soles and torso position in world W,
torso upright: each leg alone would want its own θ; the torso yaw ``ψ_T`` is the
free variable that makes them equal. ``f(ψ_T) = θ_L(ψ_T) − θ_R(ψ_T)`` is solved
by a secant iteration started at the mean of the feet yaws, ``(ψ_L + ψ_R)/2``,
with the pure-yaw slope ``√2/(1 + sin² ψ_L') + √2/(1 + sin² ψ_R')`` for its
first step (``ψ' = ψ − ψ_T``). The relation: when the soles are mirror images of
each other in the torso's sagittal plane the torso yaw is exactly the mean of
the feet yaws (the legs are then mirror images, which need the same θ); otherwise
(one foot ahead of the other, as in a step) the root moves off the mean, and a
few secant steps find it.

The range: the feet can open (``ψ_L − ψ_R > 0``, toes out) or close only as far
as the joint limits allow (:func:`feet_yaw_range`). In the pure-yaw relation
the HipYawPitch range −65.62° .. 42.44° (published Aldebaran limits, the model's
:data:`LEG_LIMITS`) gives ``2 atan(tan θ / √2)``: an opening up to about 115°
and a closing down to about −66°; in the nominal stand it is again the
HipYawPitch that binds first, at both ends. No foot-foot collision is modelled:
a closing V of this size would cross the toes.

No MultibodyPlant is used: scalar ``math`` only, for a 100 Hz control loop. The
tests check every formula by forward kinematics on the NAO MultibodyPlant with
its HipYawPitch coupler (``tests/robots/test_turn_ik.py``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from cartpush_drake.robots.leg_ik import (
    FOOT_HEIGHT,
    HIP_OFFSET_Y,
    HIP_OFFSET_Z,
    THIGH_LENGTH,
    TIBIA_LENGTH,
    hip_offset,
    stand_sole_position,
)
from cartpush_drake.robots.nao import JOINT_LIMITS, LEFT_LEG_JOINTS, RIGHT_LEG_JOINTS

__all__ = ["LEG_JOINTS_YAW", "LEG_LIMITS", "CoupledLegsIK", "feet_yaw_range",
           "leg_fk_yaw", "leg_ik_yaw", "legs_ik_coupled"]

#: Leg joint names in the order returned by :func:`leg_ik_yaw`, per side
#: (HipYawPitch first).
LEG_JOINTS_YAW = {"L": LEFT_LEG_JOINTS, "R": RIGHT_LEG_JOINTS}
#: Position limits (lower, upper) [rad] of the six joints, per side, in the
#: order of :data:`LEG_JOINTS_YAW` (the model's URDF limits).
LEG_LIMITS = {side: tuple(JOINT_LIMITS[name] for name in names)
              for side, names in LEG_JOINTS_YAW.items()}

_C45 = math.sqrt(0.5)
_PI4 = 0.25 * math.pi
_L1, _L2 = THIGH_LENGTH, TIBIA_LENGTH
_L1L2_2 = 2.0 * _L1 * _L2
_L1L2_SQ = _L1 * _L1 + _L2 * _L2
_REACH_TOL = 1e-12  # the law-of-cosines overshoot accepted as a straight knee
_LIMIT_TOL = 1e-12  # [rad] accepted beyond a joint limit (rounding)


def _sigma(side: str) -> float:
    if side == "L":
        return 1.0
    if side == "R":
        return -1.0
    raise ValueError(f"side must be 'L' or 'R', got {side!r}")


def _solve(px: float, py: float, pz: float, yaw: float, sigma: float,
           straighten: bool = False):
    """The six angles (no limit check); ValueError when the ankle is out of
    reach (``straighten``: met with the knee straight instead, as ``leg_ik``)."""
    # hip centre minus ankle, in T, then in the (yawed, flat) sole frame
    dx = -px
    dy = sigma * HIP_OFFSET_Y - py
    dz = -HIP_OFFSET_Z - pz - FOOT_HEIGHT
    cy, sy = math.cos(yaw), math.sin(yaw)
    vx = cy * dx + sy * dy
    vy = cy * dy - sy * dx
    ankle_roll = math.atan2(vy, dz)
    vyz = math.hypot(vy, dz)
    c = (vx * vx + vyz * vyz - _L1L2_SQ) / _L1L2_2
    if c > 1.0:
        if c > 1.0 + _REACH_TOL and not straighten:
            raise ValueError(
                f"sole target out of reach: hip-ankle distance "
                f"{math.hypot(vx, vyz):.6f} m > straight leg {_L1 + _L2:.6f} m")
        c = 1.0
    elif c < -1.0:
        raise ValueError(
            f"sole target too close to the hip: hip-ankle distance "
            f"{math.hypot(vx, vyz):.6f} m < {abs(_L1 - _L2):.6f} m")
    knee = math.acos(c)
    sk, ck = math.sin(knee), math.cos(knee)
    ankle_pitch = math.atan2(-_L1 * sk, _L1 * ck + _L2) - math.atan2(vx, vyz)
    # R_H = Rz(yaw) Rx(a) Ry(b): the rotation the three hip joints must make
    a, b = -ankle_roll, -(ankle_pitch + knee)
    sa, ca = math.sin(a), math.cos(a)
    sb, cb = math.sin(b), math.cos(b)
    r01 = -sy * ca
    r10, r11, r12 = sy * cb + cy * sa * sb, cy * ca, sy * sb - cy * sa * cb
    r20, r21, r22 = -ca * sb, sa, ca * cb
    # M = Rx(-sigma pi/4) R_H = Rz(-sigma theta) Rx(hip_roll - sigma pi/4) Ry(hip_pitch)
    m01 = r01
    m11 = _C45 * (r11 + sigma * r21)
    m21 = _C45 * (r21 - sigma * r11)
    m20 = r20 - sigma * r10  # (the common factor 1/sqrt(2) cancels in atan2)
    m22 = r22 - sigma * r12
    theta = -sigma * math.atan2(-m01, m11)
    hip_roll = math.atan2(m21, math.hypot(m01, m11)) + sigma * _PI4
    hip_pitch = math.atan2(-m20, m22)
    return theta, hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll


def _check_limits(angles, side: str) -> None:
    for name, q, (lo, hi) in zip(LEG_JOINTS_YAW[side], angles, LEG_LIMITS[side],
                                 strict=True):
        if not lo - _LIMIT_TOL <= q <= hi + _LIMIT_TOL:
            raise ValueError(f"{name} = {q:.6f} rad is beyond its limits "
                             f"[{lo:.6f}, {hi:.6f}] rad")


def leg_ik_yaw(p_TS, yaw: float, side: str, *,
               check_limits: bool = True) -> tuple[float, ...]:
    """The six leg angles that put the sole at ``p_TS``, flat, yawed by ``yaw``.

    Closed form (see the module docstring); with ``yaw = 0`` it equals
    :func:`cartpush_drake.robots.leg_ik.leg_ik` with HipYawPitch = 0.

    Args:
        p_TS: the sole frame origin in the torso frame T (x, y, z) [m].
        yaw: the sole's yaw about the torso z axis [rad] (sole roll and pitch
            relative to T are zero).
        side: "L" or "R".
        check_limits: raise when an angle is beyond its joint limit
            (:data:`LEG_LIMITS`).

    Returns:
        ``(HipYawPitch, HipRoll, HipPitch, KneePitch, AnklePitch, AnkleRoll)``
        [rad] of ``side`` (joint names :data:`LEG_JOINTS_YAW`); the knee is
        never bent backwards (``KneePitch ≥ 0``).

    Raises:
        ValueError: the target is out of reach (beyond the straight leg, or
            closer to the hip than the leg can fold) or, with ``check_limits``,
            needs an angle beyond its joint limit.
    """
    sigma = _sigma(side)
    angles = _solve(float(p_TS[0]), float(p_TS[1]), float(p_TS[2]), float(yaw), sigma)
    if check_limits:
        _check_limits(angles, side)
    return angles


def leg_fk_yaw(angles, side: str) -> tuple[np.ndarray, np.ndarray]:
    """Sole pose in the torso frame for the six leg angles (an independent FK).

    Args:
        angles: ``(HipYawPitch, HipRoll, HipPitch, KneePitch, AnklePitch,
            AnkleRoll)`` [rad].
        side: "L" or "R".

    Returns:
        ``(p_TS, R_TS)``: the sole origin [m] and orientation in T.
    """
    sigma = _sigma(side)
    th, hr, hp, kn, ap, ar = (float(a) for a in angles)

    def rot(axis, a):
        x, y, z = axis
        c, s, t = math.cos(a), math.sin(a), 1.0 - math.cos(a)
        return np.array([[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
                         [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
                         [t * x * z - s * y, t * y * z + s * x, t * z * z + c]])

    ex, ey = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)
    R = rot((0.0, _C45, -sigma * _C45), th) @ rot(ex, hr) @ rot(ey, hp)
    p = hip_offset(side) + R @ np.array([0.0, 0.0, -THIGH_LENGTH])
    R = R @ rot(ey, kn)
    p = p + R @ np.array([0.0, 0.0, -TIBIA_LENGTH])
    R = R @ rot(ey, ap) @ rot(ex, ar)
    return p + R @ np.array([0.0, 0.0, -FOOT_HEIGHT]), R


class CoupledLegsIK(NamedTuple):
    """Both legs' angles with one HipYawPitch, from :func:`legs_ik_coupled`.

    Args:
        torso_yaw: the torso's yaw about world z [rad] that makes both legs need
            the same HipYawPitch.
        left: the left leg's six angles (:data:`LEG_JOINTS_YAW` order) [rad].
        right: the right leg's six angles [rad], with ``right[0] == left[0]``
            (the one HipYawPitch motor; the right leg's own solution differs
            from it by at most the solver's ``tol``).
        iterations: the secant iterations used.
    """

    torso_yaw: float
    left: tuple[float, ...]
    right: tuple[float, ...]
    iterations: int


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def legs_ik_coupled(p_WL, yaw_L: float, p_WR, yaw_R: float, p_WT, *,
                    check_limits: bool = True, tol: float = 1e-13,
                    straighten: bool = False,
                    max_iter: int = 20) -> CoupledLegsIK:
    """Both legs for soles given in world, with one shared HipYawPitch angle.

    The torso (upright, its origin at ``p_WT``) is yawed by the root of
    ``θ_L(ψ_T) = θ_R(ψ_T)`` (module docstring: secant iteration from the mean of
    the feet yaws; exactly the mean for mirrored soles).

    Args:
        p_WL: the left sole origin in world (x, y, z) [m].
        yaw_L: the left sole's yaw about world z [rad] (soles flat).
        p_WR: the right sole origin in world [m].
        yaw_R: the right sole's yaw about world z [rad].
        p_WT: the torso origin in world [m].
        check_limits: raise when the solution needs an angle beyond its joint
            limit.
        tol: the accepted HipYawPitch mismatch ``|θ_L − θ_R|`` [rad].
        straighten: a sole beyond the straight leg's reach is met with the knee
            straight (as :func:`~cartpush_drake.robots.leg_ik.leg_ik` does),
            instead of raising: a walking controller's command, where the
            plant's servos and limits bind.
        max_iter: the most secant iterations.

    Returns:
        The torso yaw and both legs' angles (:class:`CoupledLegsIK`).

    Raises:
        ValueError: a sole is out of reach, an angle is beyond its limit (the
            feet yawed apart further than :func:`feet_yaw_range` allows), or the
            iteration did not converge.
    """
    tx, ty, tz = float(p_WT[0]), float(p_WT[1]), float(p_WT[2])
    lx, ly, lz = float(p_WL[0]) - tx, float(p_WL[1]) - ty, float(p_WL[2]) - tz
    rx, ry, rz = float(p_WR[0]) - tx, float(p_WR[1]) - ty, float(p_WR[2]) - tz
    yaw_L, yaw_R = float(yaw_L), float(yaw_R)

    def legs(psi):
        c, s = math.cos(psi), math.sin(psi)
        left = _solve(c * lx + s * ly, c * ly - s * lx, lz, _wrap(yaw_L - psi), 1.0,
                      straighten)
        right = _solve(c * rx + s * ry, c * ry - s * rx, rz, _wrap(yaw_R - psi), -1.0,
                       straighten)
        return left, right

    psi = yaw_L + 0.5 * _wrap(yaw_R - yaw_L)
    left, right = legs(psi)
    f = left[0] - right[0]
    sl, sr = math.sin(yaw_L - psi), math.sin(yaw_R - psi)
    slope = math.sqrt(2.0) * (1.0 / (1.0 + sl * sl) + 1.0 / (1.0 + sr * sr))
    n = 0
    while abs(f) > tol:
        if n == max_iter:
            raise ValueError(f"legs_ik_coupled did not converge in {max_iter} "
                             f"iterations (|θ_L − θ_R| = {abs(f):.3g} rad)")
        n += 1
        step = f / slope
        psi_new = psi - step
        left, right = legs(psi_new)
        f_new = left[0] - right[0]
        if f_new != f:
            slope = (f_new - f) / (psi_new - psi)
        psi, f = psi_new, f_new
    right = (left[0],) + right[1:]
    if check_limits:
        _check_limits(left, "L")
        _check_limits(right, "R")
    return CoupledLegsIK(_wrap(psi), left, right, n)


def feet_yaw_range(p_TL=None, *, tol: float = 1e-10) -> tuple[float, float]:
    """The feet yaw difference ``ψ_L − ψ_R`` the joint limits allow [rad].

    For mirrored soles (the right sole the mirror image of the left in the
    torso's sagittal plane, the torso yaw the mean of the feet yaws) each leg
    turns by half the difference; this bisects the largest half-yaw for which
    :func:`leg_ik_yaw` of the left leg stays within all its joint limits.

    Args:
        p_TL: the left sole origin in the torso frame [m]; default the nominal
            stand (:func:`cartpush_drake.robots.leg_ik.stand_sole_position`).
        tol: the bisection's resolution on the difference [rad].

    Returns:
        ``(closing, opening)``: the most negative (toes in) and the most
        positive (toes out) ``ψ_L − ψ_R`` [rad].

    Raises:
        ValueError: ``p_TL`` is not reachable with the feet parallel.
    """
    p = stand_sole_position("L") if p_TL is None else p_TL
    leg_ik_yaw(p, 0.0, "L")

    def ok(yaw):
        try:
            leg_ik_yaw(p, yaw, "L")
        except ValueError:
            return False
        return True

    bounds = []
    for sign in (-1.0, 1.0):
        lo, hi = 0.0, sign * 0.5 * math.pi
        while abs(hi - lo) > 0.5 * tol:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if ok(mid) else (lo, mid)
        bounds.append(2.0 * lo)
    return bounds[0], bounds[1]
