"""Generate ``models/nao/nao.urdf``: the project's NAO H25 V5 model for Drake.

The model is written from published figures (source tags ``[S1]``..``[S18]``
are listed in ``models/nao/README.md``).  Every number the
URDF contains is in the tables of this script; the XML is produced by code
only, no third-party model file is read or copied.

Usage::

    python models/nao/make_nao_urdf.py            # (re)writes models/nao/nao.urdf
    python models/nao/make_nao_urdf.py --check    # exit 1 if the file is stale

Conventions ([S1][S6]): x forward, y left, z up; every joint frame is
parallel to the torso frame in the zero pose (legs straight, arms forward), so
all joint origins have ``rpy = 0 0 0``.  Lengths in metres, angles in radians,
masses in kilograms, inertias in kg·m² about the link CoM (link-frame axes),
velocities in rad/s and efforts in N·m.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
URDF_PATH = HERE / "nao.urdf"

ROBOT_NAME = "NaoH25V50"

# ---------------------------------------------------------------------------
# Link lengths [m] (Aldebaran names, [S5][S1]).
# ---------------------------------------------------------------------------
NECK_OFFSET_Z = 0.1265
SHOULDER_OFFSET_Y = 0.098
SHOULDER_OFFSET_Z = 0.100
UPPER_ARM_LENGTH = 0.105
ELBOW_OFFSET_Y = 0.015
LOWER_ARM_LENGTH = 0.05595
HAND_OFFSET_X = 0.05775
HAND_OFFSET_Z = 0.01231  # docs value; the generated RHand origin -0.01213 is a typo
HIP_OFFSET_Y = 0.050
HIP_OFFSET_Z = 0.085
THIGH_LENGTH = 0.100
TIBIA_LENGTH = 0.1029
# Ankle-roll axis to sole plane.  0.04511 as in the official generated URDFs
# [S1] (docs V3.3+ say 0.04519 [S5]); torso origin 0.333 m above the sole.
FOOT_HEIGHT = 0.04511

# ---------------------------------------------------------------------------
# Joints ([S1]; degree ranges cross-checked with [S6]).
# name: (parent, child, origin xyz, axis, lower, upper, velocity, effort)
# ---------------------------------------------------------------------------
_S = 0.707106  # sin(45 deg) as published for the hip yaw-pitch axes [S1]
JOINTS: dict[str, tuple] = {
    # head
    "HeadYaw": ("torso", "Neck", (0, 0, NECK_OFFSET_Z), (0, 0, 1),
                -2.08567, 2.08567, 8.26797, 1.547),
    "HeadPitch": ("Neck", "Head", (0, 0, 0), (0, 1, 0),
                  -0.671952, 0.514872, 7.19407, 1.532),
    # left arm
    "LShoulderPitch": ("torso", "LShoulder",
                       (0, SHOULDER_OFFSET_Y, SHOULDER_OFFSET_Z), (0, 1, 0),
                       -2.08567, 2.08567, 8.26797, 1.329),
    "LShoulderRoll": ("LShoulder", "LBicep", (0, 0, 0), (0, 0, 1),
                      -0.314159, 1.32645, 7.19407, 1.7835),
    "LElbowYaw": ("LBicep", "LElbow", (UPPER_ARM_LENGTH, ELBOW_OFFSET_Y, 0),
                  (1, 0, 0), -2.08567, 2.08567, 8.26797, 1.547),
    "LElbowRoll": ("LElbow", "LForeArm", (0, 0, 0), (0, 0, 1),
                   -1.54462, -0.0349066, 7.19407, 1.532),
    "LWristYaw": ("LForeArm", "l_wrist", (LOWER_ARM_LENGTH, 0, 0), (1, 0, 0),
                  -1.82387, 1.82387, 24.6229, 0.4075),
    "LHand": ("l_wrist", "l_fingers", (HAND_OFFSET_X, 0, -HAND_OFFSET_Z),
              (1, 0, 0), 0.0, 1.0, 8.33, 0.292),
    # right arm
    "RShoulderPitch": ("torso", "RShoulder",
                       (0, -SHOULDER_OFFSET_Y, SHOULDER_OFFSET_Z), (0, 1, 0),
                       -2.08567, 2.08567, 8.26797, 1.329),
    "RShoulderRoll": ("RShoulder", "RBicep", (0, 0, 0), (0, 0, 1),
                      -1.32645, 0.314159, 7.19407, 1.783),
    "RElbowYaw": ("RBicep", "RElbow", (UPPER_ARM_LENGTH, -ELBOW_OFFSET_Y, 0),
                  (1, 0, 0), -2.08567, 2.08567, 8.26797, 1.547),
    "RElbowRoll": ("RElbow", "RForeArm", (0, 0, 0), (0, 0, 1),
                   0.0349066, 1.54462, 7.19407, 1.532),
    "RWristYaw": ("RForeArm", "r_wrist", (LOWER_ARM_LENGTH, 0, 0), (1, 0, 0),
                  -1.82387, 1.82387, 24.6229, 0.4075),
    "RHand": ("r_wrist", "r_fingers", (HAND_OFFSET_X, 0, -HAND_OFFSET_Z),
              (1, 0, 0), 0.0, 1.0, 8.33, 0.292),
    # left leg
    "LHipYawPitch": ("torso", "LPelvis", (0, HIP_OFFSET_Y, -HIP_OFFSET_Z),
                     (0, _S, -_S), -1.14529, 0.740718, 4.16174, 3.348),
    "LHipRoll": ("LPelvis", "LHip", (0, 0, 0), (1, 0, 0),
                 -0.379435, 0.79046, 4.16174, 3.348),
    "LHipPitch": ("LHip", "LThigh", (0, 0, 0), (0, 1, 0),
                  -1.53589, 0.48398, 6.40239, 3.023),
    "LKneePitch": ("LThigh", "LTibia", (0, 0, -THIGH_LENGTH), (0, 1, 0),
                   -0.0923279, 2.11255, 6.40239, 3.023),
    "LAnklePitch": ("LTibia", "LAnklePitch", (0, 0, -TIBIA_LENGTH), (0, 1, 0),
                    -1.18944, 0.922581, 6.40239, 3.023),
    "LAnkleRoll": ("LAnklePitch", "l_ankle", (0, 0, 0), (1, 0, 0),
                   -0.397761, 0.768992, 4.16174, 3.348),
    # right leg (RKneePitch: V5 URDF range = left range [S1])
    "RHipYawPitch": ("torso", "RPelvis", (0, -HIP_OFFSET_Y, -HIP_OFFSET_Z),
                     (0, _S, _S), -1.14529, 0.740718, 4.16174, 3.348),
    "RHipRoll": ("RPelvis", "RHip", (0, 0, 0), (1, 0, 0),
                 -0.79046, 0.379435, 4.16174, 3.348),
    "RHipPitch": ("RHip", "RThigh", (0, 0, 0), (0, 1, 0),
                  -1.53589, 0.48398, 6.40239, 3.0226),
    "RKneePitch": ("RThigh", "RTibia", (0, 0, -THIGH_LENGTH), (0, 1, 0),
                   -0.0923279, 2.11255, 6.40239, 3.0226),
    "RAnklePitch": ("RTibia", "RAnklePitch", (0, 0, -TIBIA_LENGTH), (0, 1, 0),
                    -1.1863, 0.932006, 6.40239, 3.0226),
    "RAnkleRoll": ("RAnklePitch", "r_ankle", (0, 0, 0), (1, 0, 0),
                   -0.768992, 0.397761, 4.16174, 3.348),
}

#: One motor drives both hip yaw-pitch joints: RHipYawPitch = LHipYawPitch
#: (multiplier 1, offset 0) [S1][S8].  No transmission for the mimic joint.
MIMIC = {"RHipYawPitch": ("LHipYawPitch", 1.0, 0.0)}

# ---------------------------------------------------------------------------
# Links: mass [kg], CoM [m] in the link frame, inertia about the CoM
# (ixx, ixy, ixz, iyy, iyz, izz) [kg m^2]  (V5, [S1]).
# The wrist link includes the hand; the finger/thumb links are lumped into a
# single "fingers" link with the generator's dummy inertial (2e-6 kg, [S4]).
# ---------------------------------------------------------------------------
LINKS: dict[str, tuple] = {
    "torso": (1.04956, (-0.00413, 0, 0.04342),
              (0.00308361, 1.43116e-05, -3.30211e-05, 0.0028835, -2.70793e-05,
               0.0015924)),
    "Neck": (0.07842, (-1e-05, 0, -0.02742),
             (1.60324e-05, 1.57e-09, 3.16276e-09, 1.70394e-05, -5.295e-08,
              5.53372e-06)),
    "Head": (0.60533, (-0.00112, 0, 0.05258),
             (0.000957766, 8.78814e-06, 5.33702e-06, 0.000816836, -2.99579e-05,
              0.000984976)),
    "LShoulder": (0.09304, (-0.00165, -0.02663, 0.00014),
                  (1.83025e-05, 2.06011e-06, 1.88776e-09, 1.39005e-05,
                   -3.66592e-07, 2.01862e-05)),
    "LBicep": (0.15777, (0.02455, 0.00563, 0.0033),
               (8.7181e-05, -2.53381e-05, -1.4213e-05, 0.000274712, 4.71439e-07,
                0.000241812)),
    "LElbow": (0.06483, (-0.02744, 0, -0.00014),
               (5.59588e-06, 4.21e-09, 2.92241e-07, 2.66179e-05, -1.84e-09,
                2.76294e-05)),
    "LForeArm": (0.07761, (0.02556, 0.00281, 0.00076),
                 (2.46746e-05, 3.23152e-06, 1.58221e-06, 3.83837e-05,
                  1.39194e-07, 3.59708e-05)),
    "l_wrist": (0.18533, (0.03434, -0.00088, 0.00308),
                (6.86477e-05, 1.15465e-07, -2.87254e-06, 0.000135756,
                 2.67539e-06, 0.000133228)),
    "RShoulder": (0.09304, (-0.00165, 0.02663, 0.00014),
                  (1.83025e-05, -2.06011e-06, 1.88776e-09, 1.39005e-05,
                   3.66592e-07, 2.01862e-05)),
    "RBicep": (0.15777, (0.02455, -0.00563, 0.0033),
               (0.000103401, 5.48849e-05, -1.32643e-05, 0.00027077,
                9.16707e-06, 0.000254529)),
    "RElbow": (0.06483, (-0.02744, 0, -0.00014),
               (5.59588e-06, 4.21e-09, 2.92241e-07, 2.66179e-05, -1.84e-09,
                2.76294e-05)),
    "RForeArm": (0.07761, (0.02556, -0.00281, 0.00076),
                 (2.47331e-05, -3.2418e-06, 9.06451e-07, 3.84719e-05,
                  -1.38804e-07, 3.59319e-05)),
    "r_wrist": (0.18533, (0.03434, 0.00088, 0.00308),
                (6.86477e-05, 1.13165e-05, -2.87254e-06, 0.000135756,
                 3.68003e-06, 0.000133228)),
    "LPelvis": (0.06981, (-0.00781, -0.01114, 0.02661),
                (2.3407e-05, 1.07922e-06, -1.76003e-06, 4.76355e-05,
                 2.76058e-06, 4.97021e-05)),
    "LHip": (0.14053, (-0.01549, 0.00029, -0.00515),
             (2.38445e-05, -6.53605e-07, 7.12893e-06, 6.08246e-05,
              -2.14072e-07, 5.43691e-05)),
    "LThigh": (0.38968, (0.00138, 0.00221, -0.05373),
               (0.000509844, 2.11296e-06, 5.64129e-05, 0.000465358,
                -7.91029e-06, 0.000301098)),
    "LTibia": (0.30142, (0.00453, 0.00225, -0.04936),
               (0.000446171, 3.70584e-06, -3.09008e-05, 0.000388084,
                6.01953e-06, 0.000185516)),
    "LAnklePitch": (0.13416, (0.00045, 0.00029, 0.00685),
                    (3.22034e-05, -8.83212e-09, 4.27549e-06, 6.7943e-05,
                     2.84849e-07, 5.48269e-05)),
    "l_ankle": (0.17184, (0.02542, 0.0033, -0.03239),
                (8.72911e-05, 8.71925e-06, -2.10563e-06, 0.000353024,
                 3.73459e-07, 0.000412846)),
    "RPelvis": (0.06981, (-0.00781, 0.01114, 0.02661),
                (3.18766e-05, -1.07152e-06, -1.77295e-06, 5.18361e-05,
                 -7.00664e-06, 5.39657e-05)),
    "RHip": (0.14053, (-0.01549, -0.00029, -0.00515),
             (2.38475e-05, 6.12085e-07, 7.10235e-06, 6.0824e-05, 2.12392e-07,
              5.43727e-05)),
    "RThigh": (0.38968, (0.00138, -0.00221, -0.05373),
               (0.000510607, -2.02799e-06, 5.69893e-05, 0.0004665, 7.09563e-06,
                0.000301333)),
    "RTibia": (0.30142, (0.00453, -0.00225, -0.04936),
               (0.000446921, -3.96872e-06, -3.94009e-05, 0.000387711,
                -5.00034e-06, 0.000183741)),
    "RAnklePitch": (0.13416, (0.00045, -0.00029, 0.00685),
                    (3.22017e-05, 4.68321e-08, 4.28821e-06, 6.79885e-05,
                     -2.71089e-07, 5.48747e-05)),
    "r_ankle": (0.17184, (0.02542, -0.0033, -0.03239),
                (8.71513e-05, -8.53992e-06, -2.35184e-06, 0.000352156,
                 -4.81708e-07, 0.000412125)),
    # lumped fingers and thumb, moved by L/RHand (dummy inertial as in [S4])
    "l_fingers": (2e-06, (0, 0, 0), (1.1e-09, 0, 0, 1.1e-09, 0, 1.1e-09)),
    "r_fingers": (2e-06, (0, 0, 0), (1.1e-09, 0, 0, 1.1e-09, 0, 1.1e-09)),
}

# ---------------------------------------------------------------------------
# Massless frames, as fixed joints to links without inertia (Drake accepts
# massless bodies at the end of weld joints).  name: (parent, xyz) [S1][S8][S10]
# ---------------------------------------------------------------------------
FIXED_FRAMES: dict[str, tuple] = {
    "l_sole": ("l_ankle", (0, 0, -FOOT_HEIGHT)),
    "r_sole": ("r_ankle", (0, 0, -FOOT_HEIGHT)),
    # Arm effector (HandOffsetX, 0, -HandOffsetZ) rigidly on the wrist [S8]:
    # the hand point used for the hands-on-handle coupling.
    "l_gripper": ("l_wrist", (HAND_OFFSET_X, 0, -HAND_OFFSET_Z)),
    "r_gripper": ("r_wrist", (HAND_OFFSET_X, 0, -HAND_OFFSET_Z)),
    "ImuTorsoAccelerometer_frame": ("torso", (-0.008, 0.00606, 0.027)),
    "ImuTorsoGyrometer_frame": ("torso", (-0.008, 0.006, 0.029)),
    "gaze": ("Head", (0.05871, 0, 0.06364)),
}

# ---------------------------------------------------------------------------
# FSRs: x, y in the ankle-roll frame (l_ankle / r_ankle) [S9][S1].  The
# collision spheres (radius FSR_RADIUS) have their lowest point on the sole
# plane z = -FOOT_HEIGHT.
# ---------------------------------------------------------------------------
FSR_RADIUS = 0.005
FOOT_FRICTION = 1.0  # default Coulomb friction of the sole spheres [-]
FSRS: dict[str, tuple] = {
    "l_fsr_front_left": ("l_ankle", 0.07025, 0.0299),
    "l_fsr_front_right": ("l_ankle", 0.07025, -0.0231),
    "l_fsr_rear_left": ("l_ankle", -0.03025, 0.0299),
    "l_fsr_rear_right": ("l_ankle", -0.02965, -0.0191),
    "r_fsr_front_left": ("r_ankle", 0.07025, 0.0231),
    "r_fsr_front_right": ("r_ankle", 0.07025, -0.0299),
    "r_fsr_rear_left": ("r_ankle", -0.03025, 0.0191),
    "r_fsr_rear_right": ("r_ankle", -0.02965, -0.0299),
}

# ---------------------------------------------------------------------------
# Visual and coarse collision geometry (simple shapes; sizes are the model's
# own choices, chosen so the figure reads as a NAO).  Each entry:
# (shape, dims, xyz, rpy, material) with shape in {box, sphere, cylinder,
# capsule}; box dims = (x, y, z), sphere = (r,), cylinder/capsule = (r, length)
# along the shape's local z axis.
# ---------------------------------------------------------------------------
WHITE = "nao_white"
GREY = "nao_grey"
DARK = "nao_dark"
MATERIALS = {
    WHITE: (0.93, 0.93, 0.92, 1.0),
    GREY: (0.55, 0.56, 0.58, 1.0),
    DARK: (0.18, 0.19, 0.21, 1.0),
}
_X = (0, math.pi / 2, 0)  # rotates a z-axis shape onto x
_Y = (math.pi / 2, 0, 0)  # rotates a z-axis shape onto y


def _arm_visuals(side: int) -> dict[str, list]:
    """Visual shapes of one arm; ``side`` = +1 left, -1 right."""
    p = "L" if side > 0 else "R"
    w = "l" if side > 0 else "r"
    return {
        f"{p}Shoulder": [
            ("sphere", (0.026,), (0, 0, 0), (0, 0, 0), GREY),
            ("cylinder", (0.028, 0.02), (0, -side * 0.012, 0), _Y, WHITE),
        ],
        f"{p}Bicep": [
            ("capsule", (0.022, 0.06), (0.05, side * 0.008, 0), _X, WHITE),
        ],
        f"{p}Elbow": [
            ("cylinder", (0.019, 0.03), (-0.012, 0, 0), _X, GREY),
        ],
        f"{p}ForeArm": [
            ("capsule", (0.021, 0.035), (0.028, 0, 0), _X, WHITE),
        ],
        f"{w}_wrist": [
            ("cylinder", (0.02, 0.02), (0.008, 0, 0), _X, GREY),
            ("box", (0.05, 0.034, 0.034), (0.038, 0, -0.004), (0, 0, 0), WHITE),
        ],
        f"{w}_fingers": [
            ("box", (0.03, 0.008, 0.01), (0.012, side * 0.01, 0), (0, 0, 0), GREY),
            ("box", (0.03, 0.008, 0.01), (0.012, -side * 0.005, 0), (0, 0, 0), GREY),
            ("box", (0.022, 0.008, 0.01), (0.0, -side * 0.016, 0.012), (0, 0, 0),
             GREY),
        ],
    }


def _leg_visuals(side: int) -> dict[str, list]:
    """Visual shapes of one leg; ``side`` = +1 left, -1 right."""
    p = "L" if side > 0 else "R"
    w = "l" if side > 0 else "r"
    # sole outline (derived consensus of [S12][S14][S18]): x -0.048..0.112,
    # y -0.038..0.050 (left foot; mirrored for the right).
    foot_cx = 0.5 * (-0.048 + 0.112)
    foot_cy = side * 0.5 * (0.050 - 0.038)
    return {
        f"{p}Pelvis": [
            ("sphere", (0.02,), (0, 0, 0), (0, 0, 0), GREY),
        ],
        f"{p}Hip": [
            ("cylinder", (0.022, 0.04), (-0.005, 0, 0), _X, GREY),
        ],
        f"{p}Thigh": [
            ("box", (0.058, 0.052, 0.07), (0.004, 0, -0.045), (0, 0, 0), WHITE),
            ("cylinder", (0.024, 0.045), (0, 0, -0.1), _Y, GREY),
        ],
        f"{p}Tibia": [
            ("box", (0.056, 0.05, 0.065), (0.006, 0, -0.05), (0, 0, 0), WHITE),
            ("box", (0.012, 0.036, 0.03), (0.033, 0, -0.02), (0, 0, 0), GREY),
        ],
        f"{p}AnklePitch": [
            ("cylinder", (0.017, 0.05), (0, 0, 0), _Y, GREY),
        ],
        f"{w}_ankle": [
            ("box", (0.16, 0.088, 0.018), (foot_cx, foot_cy, -FOOT_HEIGHT + 0.009),
             (0, 0, 0), WHITE),
            ("box", (0.085, 0.06, 0.022), (0.01, side * 0.003, -0.026), (0, 0, 0),
             GREY),
        ],
    }


VISUALS: dict[str, list] = {
    "torso": [
        ("box", (0.085, 0.125, 0.085), (-0.008, 0, 0.062), (0, 0, 0), WHITE),
        ("box", (0.07, 0.1, 0.075), (-0.006, 0, -0.005), (0, 0, 0), GREY),
        ("box", (0.066, 0.13, 0.035), (-0.01, 0, -0.06), (0, 0, 0), WHITE),
        ("cylinder", (0.012, 0.006), (0.0455, 0, 0.055), _X, GREY),  # chest button
        ("cylinder", (0.02, 0.02), (-0.005, 0, 0.112), (0, 0, 0), GREY),  # collar
    ],
    "Neck": [
        ("cylinder", (0.016, 0.03), (0, 0, -0.01), (0, 0, 0), GREY),
    ],
    "Head": [
        ("sphere", (0.062,), (-0.005, 0, 0.058), (0, 0, 0), WHITE),
        ("box", (0.012, 0.09, 0.045), (0.05, 0, 0.052), (0, 0, 0), DARK),  # face
        ("cylinder", (0.011, 0.006), (0.057, 0.028, 0.058), _X, GREY),  # eyes
        ("cylinder", (0.011, 0.006), (0.057, -0.028, 0.058), _X, GREY),
        ("cylinder", (0.03, 0.016), (-0.008, 0.062, 0.052), _Y, GREY),  # ears
        ("cylinder", (0.03, 0.016), (-0.008, -0.062, 0.052), _Y, GREY),
    ],
}
for _side in (1, -1):
    VISUALS.update(_arm_visuals(_side))
    VISUALS.update(_leg_visuals(_side))

COLLISIONS: dict[str, list] = {
    "torso": [("box", (0.08, 0.12, 0.2), (-0.008, 0, 0.03), (0, 0, 0))],
    "Head": [("sphere", (0.06,), (-0.005, 0, 0.058), (0, 0, 0))],
    "LForeArm": [("capsule", (0.02, 0.05), (0.04, 0, 0), _X)],
    "RForeArm": [("capsule", (0.02, 0.05), (0.04, 0, 0), _X)],
    # shins: lowest point 0.097 m below the knee, 0.051 m above the sole
    "LTibia": [("capsule", (0.022, 0.05), (0.006, 0, -0.05), (0, 0, 0))],
    "RTibia": [("capsule", (0.022, 0.05), (0.006, 0, -0.05), (0, 0, 0))],
}


# ---------------------------------------------------------------------------
# XML writer
# ---------------------------------------------------------------------------
def _f(v: float) -> str:
    """Formats a number compactly and deterministically."""
    if abs(v) < 1e-15:
        return "0"
    return f"{v:.10g}"


def _v(vals) -> str:
    return " ".join(_f(float(x)) for x in vals)


def _shape_xml(shape: str, dims: tuple) -> str:
    if shape == "box":
        return f'<box size="{_v(dims)}"/>'
    if shape == "sphere":
        return f'<sphere radius="{_f(dims[0])}"/>'
    if shape == "cylinder":
        return f'<cylinder radius="{_f(dims[0])}" length="{_f(dims[1])}"/>'
    if shape == "capsule":
        return f'<capsule radius="{_f(dims[0])}" length="{_f(dims[1])}"/>'
    raise ValueError(f"unknown shape {shape!r}")


def _link_xml(name: str) -> list[str]:
    out = [f'  <link name="{name}">']
    if name in LINKS:
        mass, com, (ixx, ixy, ixz, iyy, iyz, izz) = LINKS[name]
        out += [
            "    <inertial>",
            f'      <origin xyz="{_v(com)}" rpy="0 0 0"/>',
            f'      <mass value="{_f(mass)}"/>',
            f'      <inertia ixx="{_f(ixx)}" ixy="{_f(ixy)}" ixz="{_f(ixz)}"'
            f' iyy="{_f(iyy)}" iyz="{_f(iyz)}" izz="{_f(izz)}"/>',
            "    </inertial>",
        ]
    for i, (shape, dims, xyz, rpy, mat) in enumerate(VISUALS.get(name, [])):
        out += [
            f'    <visual name="{name}_visual{i}">',
            f'      <origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>',
            f"      <geometry>{_shape_xml(shape, dims)}</geometry>",
            f'      <material name="{mat}"/>',
            "    </visual>",
        ]
    for i, (shape, dims, xyz, rpy) in enumerate(COLLISIONS.get(name, [])):
        out += [
            f'    <collision name="{name}_collision{i}">',
            f'      <origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>',
            f"      <geometry>{_shape_xml(shape, dims)}</geometry>",
            "    </collision>",
        ]
    for fsr, (parent, x, y) in FSRS.items():
        if parent != name:
            continue
        z = -FOOT_HEIGHT + FSR_RADIUS
        out += [
            f'    <collision name="{fsr}">',
            f'      <origin xyz="{_v((x, y, z))}" rpy="0 0 0"/>',
            f'      <geometry><sphere radius="{_f(FSR_RADIUS)}"/></geometry>',
            "      <drake:proximity_properties>",
            f'        <drake:mu_dynamic value="{_f(FOOT_FRICTION)}"/>',
            f'        <drake:mu_static value="{_f(FOOT_FRICTION)}"/>',
            "      </drake:proximity_properties>",
            "    </collision>",
        ]
    out.append("  </link>")
    return out


def _joint_xml(name: str) -> list[str]:
    parent, child, xyz, axis, lo, hi, vel, eff = JOINTS[name]
    out = [
        f'  <joint name="{name}" type="revolute">',
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
        f'    <origin xyz="{_v(xyz)}" rpy="0 0 0"/>',
        f'    <axis xyz="{_v(axis)}"/>',
        f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" velocity="{_f(vel)}"'
        f' effort="{_f(eff)}"/>',
    ]
    if name in MIMIC:
        leader, mult, off = MIMIC[name]
        out.append(
            f'    <mimic joint="{leader}" multiplier="{_f(mult)}"'
            f' offset="{_f(off)}"/>'
        )
    out.append("  </joint>")
    return out


def _transmission_xml(name: str) -> list[str]:
    return [
        f'  <transmission name="{name}_transmission">',
        "    <type>transmission_interface/SimpleTransmission</type>",
        f'    <joint name="{name}">',
        "      <hardwareInterface>EffortJointInterface</hardwareInterface>",
        "    </joint>",
        f'    <actuator name="{name}_motor">',
        "      <mechanicalReduction>1</mechanicalReduction>",
        "    </actuator>",
        "  </transmission>",
    ]


def generate() -> str:
    """Returns the URDF text (deterministic)."""
    out = [
        '<?xml version="1.0"?>',
        "<!-- GENERATED by models/nao/make_nao_urdf.py; do not edit by hand.",
        "     NAO H25 V5 written from published figures (models/nao/README.md).",
        "     SPDX-License-Identifier: BSD-3-Clause -->",
        f'<robot name="{ROBOT_NAME}" xmlns:drake="http://drake.mit.edu">',
    ]
    for mat, rgba in MATERIALS.items():
        out += [f'  <material name="{mat}">', f'    <color rgba="{_v(rgba)}"/>',
                "  </material>"]
    links = ["torso"] + [JOINTS[j][1] for j in JOINTS] + list(FIXED_FRAMES)
    for link in links:
        out += _link_xml(link)
    for joint in JOINTS:
        out += _joint_xml(joint)
    for frame, (parent, xyz) in FIXED_FRAMES.items():
        out += [
            f'  <joint name="{frame}_fixedjoint" type="fixed">',
            f'    <parent link="{parent}"/>',
            f'    <child link="{frame}"/>',
            f'    <origin xyz="{_v(xyz)}" rpy="0 0 0"/>',
            "  </joint>",
        ]
    for joint in JOINTS:
        if joint not in MIMIC:
            out += _transmission_xml(joint)
    # No robot self-collision: every link in one group that ignores itself.
    out.append('  <drake:collision_filter_group name="nao_self">')
    for link in links:
        out.append(f'    <drake:member link="{link}"/>')
    out.append('    <drake:ignored_collision_filter_group name="nao_self"/>')
    out.append("  </drake:collision_filter_group>")
    out.append("</robot>")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Writes (or, with ``--check``, verifies) ``models/nao/nao.urdf``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="exit 1 if the committed URDF differs from the tables")
    ap.add_argument("--out", type=Path, default=URDF_PATH)
    args = ap.parse_args(argv)
    text = generate()
    if args.check:
        ok = args.out.exists() and args.out.read_text() == text
        print("up to date" if ok else f"{args.out} is stale")
        return 0 if ok else 1
    args.out.write_text(text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
