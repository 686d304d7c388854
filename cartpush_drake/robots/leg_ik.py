"""Closed-form inverse kinematics of a NAO leg with HipYawPitch = 0.

NAO's three hip axes (yaw-pitch, roll, pitch) meet at one point, so with the
yaw-pitch joint held at zero each leg is the chain hip roll (x), hip pitch (y),
knee pitch (y), ankle pitch (y), ankle roll (x). With the sole kept parallel to
the torso (upright torso, flat feet, no yaw) the five angles follow in closed
form.

Frames: the torso frame T (x forward, y left, z up; the URDF ``torso`` link).
Link lengths are those of :mod:`cartpush_drake.robots.nao` (the published H25 link lengths):

* hip joint centre at ``(0, ±HIP_OFFSET_Y, −HIP_OFFSET_Z)`` in T,
* thigh ``THIGH_LENGTH`` and tibia ``TIBIA_LENGTH`` along −z at the zero pose,
* sole ``FOOT_HEIGHT`` below the ankle-roll axis.

The tests check every formula by forward kinematics against the NAO
MultibodyPlant (``tests/test_walking_ik.py``).
"""

from __future__ import annotations

import math

import numpy as np

from cartpush_drake.robots.nao import FOOT_HEIGHT, HIP_OFFSET_Y, HIP_OFFSET_Z
from cartpush_drake.robots.nao import THIGH as THIGH_LENGTH
from cartpush_drake.robots.nao import TIBIA as TIBIA_LENGTH

__all__ = ["FOOT_HEIGHT", "HIP_OFFSET_Y", "HIP_OFFSET_Z", "LEG_JOINTS",
           "STRAIGHT_LEG_SOLE_Z", "THIGH_LENGTH", "TIBIA_LENGTH", "hip_offset",
           "leg_fk", "leg_ik", "stand_sole_position"]

#: Leg joint names in the order returned by :func:`leg_ik`, per side.
LEG_JOINTS = {
    side: tuple(f"{side}{j}" for j in ("HipRoll", "HipPitch", "KneePitch",
                                       "AnklePitch", "AnkleRoll"))
    for side in ("L", "R")
}

#: The sole's z in T at the zero pose (legs straight) [m].
STRAIGHT_LEG_SOLE_Z = -(HIP_OFFSET_Z + THIGH_LENGTH + TIBIA_LENGTH + FOOT_HEIGHT)


def hip_offset(side: str) -> np.ndarray:
    """Hip joint centre in the torso frame for ``side`` "L" or "R" [m]."""
    if side not in ("L", "R"):
        raise ValueError(f"side must be 'L' or 'R', got {side!r}")
    s = 1.0 if side == "L" else -1.0
    return np.array([0.0, s * HIP_OFFSET_Y, -HIP_OFFSET_Z])


def leg_ik(p_TS, side: str) -> tuple[float, float, float, float, float]:
    """Leg angles that put the sole origin at ``p_TS`` with the sole parallel to T.

    Args:
        p_TS: the sole frame origin in the torso frame (x, y, z) [m].
        side: "L" or "R".

    Returns:
        ``(HipRoll, HipPitch, KneePitch, AnklePitch, AnkleRoll)`` [rad]. A target
        out of reach is met with the knee straight (the acos is clamped); the
        knee never bends backwards (``KneePitch ≥ 0``).
    """
    h = hip_offset(side)
    # ankle (pitch/roll axes intersection) relative to the hip centre
    px = float(p_TS[0]) - h[0]
    py = float(p_TS[1]) - h[1]
    pz = float(p_TS[2]) + FOOT_HEIGHT - h[2]
    hip_roll = math.atan2(py, -pz)
    # coordinates of the ankle in the hip-rolled leg plane (x, z'), z' < 0
    zp = -math.hypot(py, pz)
    c = (px * px + zp * zp - THIGH_LENGTH**2 - TIBIA_LENGTH**2) / (
        2.0 * THIGH_LENGTH * TIBIA_LENGTH)
    knee = math.acos(min(1.0, max(-1.0, c)))
    # ankle in the thigh frame at hip pitch 0: R_y(knee) (0, 0, −tibia) + (0, 0, −thigh)
    vx = -TIBIA_LENGTH * math.sin(knee)
    vz = -THIGH_LENGTH - TIBIA_LENGTH * math.cos(knee)
    hip_pitch = math.atan2(vx, -vz) - math.atan2(px, -zp)
    ankle_pitch = -(hip_pitch + knee)
    ankle_roll = -hip_roll
    return hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll


def leg_fk(angles, side: str) -> np.ndarray:
    """Sole origin in the torso frame for the five leg angles (HipYawPitch = 0) [m].

    An independent forward kinematics of the same chain (used to check
    :func:`leg_ik`; the tests also check it against the MultibodyPlant).
    """
    hr, hp, kn, ap, ar = (float(a) for a in angles)

    def rx(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

    def ry(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    R = rx(hr) @ ry(hp)
    p = hip_offset(side) + R @ np.array([0.0, 0.0, -THIGH_LENGTH])
    R = R @ ry(kn)
    p = p + R @ np.array([0.0, 0.0, -TIBIA_LENGTH])
    R = R @ ry(ap) @ rx(ar)
    return p + R @ np.array([0.0, 0.0, -FOOT_HEIGHT])


def stand_sole_position(side: str, hip_pitch: float = -0.45,
                        knee: float = 0.9) -> np.ndarray:
    """The sole origin in T for a symmetric crouch (the nominal stand) [m].

    ``hip_pitch`` and ``knee`` [rad] with ankle pitch ``−(hip_pitch + knee)``,
    i.e. the sole stays parallel to the torso.
    """
    return leg_fk((0.0, hip_pitch, knee, -(hip_pitch + knee), 0.0), side)
