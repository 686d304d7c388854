"""FsrZmp: the FSR ZMP and CoPs a NAO computes, in the world of its belief.

A NAO knows where its FSRs are on its soles (``nao.FSR_POSITIONS``, the sole
frames ``l_sole`` / ``r_sole``), where its soles are relative to each other
(joint encoders and the IMU's attitude, by forward kinematics) and where it
planned to put its feet (the live :class:`~cartpush_drake.gait.FootstepPlan`
on the ``plan`` input, from the
:class:`~cartpush_drake.systems.footstep_planner.FootstepPlanner`); it
does not know where its feet really are. From these alone this system places
the 8 FSR sites and weighs them with the readings F_k:

.. math::  \\mathrm{CoP} = \\frac{\\sum_k F_k\\, p_k}{\\sum_k F_k}

per foot (``cop_left``, ``cop_right``) and over all 8 sensors (``zmp``).

**The frame (B, the world of the robot's belief).** On a private kinematic
context of the plant (a scratch context, not state) the joints are set to the
encoder angles and the torso to the IMU's orientation ``R_WT`` (yaw included)
at the origin. B has the axes of that IMU world frame (gravity along −z; on a
planned uniform slope the slope's frame, as everywhere) and is translated so
that the **support sole** — the foot whose FSR sum is the larger, the left one
on a tie — has its sole-frame origin at the (x, y) the plan gives that foot at
``t − period`` (the readings are those of the previous tick); the other sole
and its sensors follow from the kinematics. A site is
``p_k = (X_foot · (x_k, y_k, 0))_xy + (p_plan,s − X_s.translation())_xy``
with ``X`` the sole poses on the kinematic context and s the support sole.
When the robot stands where it planned, B is the world frame; when its feet
drifted, B moves with the support foot, so ``zmp`` minus the planned support
sole is the measured ZMP relative to the real support sole. No pose of the
simulated robot enters.

The outputs are computed when pulled (direct feedthrough, no extra tick of
delay; a cache entry computes the kinematics once per input change). When a
foot's summed reading (both feet's for ``zmp``) is below ``min_load`` its CoP
holds the last value it had at a tick (0, 0 before the first): a periodic
update every ``period`` keeps those last values in the state. ``fsr_sites``
(the 8 sites in B) lets a downstream system (the fault detector) weigh
corrected readings at the same sites.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.common.value import AbstractValue
from pydrake.math import RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from cartpush_drake.gait import declare_plan_input
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.frames import LevelPose, nao_frames

N_FSR = 8  # 4 per foot, left first (``nao.FSR_NAMES``)
#: Rows of the held CoPs in the state: cop_left, cop_right, zmp.
_HELD = {"cop_left": slice(0, 2), "cop_right": slice(2, 4), "zmp": slice(4, 6)}
#: The readings each CoP weighs.
_SENSORS = {"cop_left": range(0, 4), "cop_right": range(4, 8), "zmp": range(0, 8)}


def weighted_cop(forces, sites, previous, min_load: float) -> tuple[float, float]:
    """``Σ F_k p_k / Σ F_k`` over the given readings ``forces`` [N] and their
    sites (k, 2) [m]; ``previous`` when ``Σ F_k < min_load`` [N]."""
    total = sx = sy = 0.0
    for f, (x, y) in zip(forces, sites, strict=True):
        total += f
        sx += f * x
        sy += f * y
    if total < min_load:
        return float(previous[0]), float(previous[1])
    return sx / total, sy / total


class FsrZmp(LeafSystem):
    """The FSR ZMP and CoPs from the readings, the encoders, the IMU and the plan.

    .. pydrake_system::

        name: FsrZmp
        input_ports:
        - fsr_forces
        - joint_positions
        - imu_orientation
        - plan
        output_ports:
        - zmp
        - cop_left
        - cop_right
        - foot_forces
        - fsr_sites

    Ports:
        fsr_forces: the 8 FSR readings in ``nao.FSR_NAMES`` order [N].
        joint_positions: the 26 encoder angles in ``nao.JOINT_NAMES`` order [rad].
        imu_orientation: torso orientation quaternion (w, x, y, z) from the IMU.
        plan: the footstep plan (``FootstepPlanner.plan``): the planned sole
            positions, read at ``t − period``.
        zmp: (x, y) of the CoP of the 8 readings in B (module doc) [m].
        cop_left, cop_right: (x, y) of each foot's CoP in B [m].
        foot_forces: the summed readings (left, right) [N].
        fsr_sites: the 8 sites' (x, y) in B, ``[x_0, y_0, …, x_7, y_7]`` [m].

    Args:
        plant: the finalized plant holding the NAO (kinematics only).
        nao: the NAO model instance.
        period: the control period [s] (the hold's update; the plan is read
            at ``t − period``).
        min_load: smallest summed reading for which a CoP is updated [N].
    """

    def __init__(self, plant: MultibodyPlant, nao: ModelInstanceIndex,
                 period: float = 0.01, min_load: float = 0.5):
        super().__init__()
        if not period > 0.0:
            raise ValueError(f"FsrZmp: period must be > 0 s, got {period}")
        self._plant = plant
        self._kin = plant.CreateDefaultContext()
        self._period = float(period)
        self._min_load = float(min_load)
        frames = nao_frames(plant, nao)
        self._torso, self._joints, self._soles = frames.torso, frames.joints, frames.soles
        self._pose = LevelPose(plant, nao, frames)
        self._sites_S = [np.array([*nao_model.FSR_POSITIONS[n], 0.0])
                         for n in nao_model.FSR_NAMES]
        # per sole, its 4 sites as the columns of a (3, 4) matrix
        self._sites_foot = [np.array(self._sites_S[4 * k:4 * k + 4]).T for k in range(2)]

        self.fsr_forces_input = self.DeclareVectorInputPort("fsr_forces", N_FSR)
        self.joint_positions_input = self.DeclareVectorInputPort(
            "joint_positions", len(self._joints))
        self.imu_orientation_input = self.DeclareVectorInputPort("imu_orientation", 4)
        self.plan_input = declare_plan_input(self)
        self._held_index = self.DeclareDiscreteState(6)
        inputs = {self.fsr_forces_input.ticket(), self.joint_positions_input.ticket(),
                  self.imu_orientation_input.ticket(), self.plan_input.ticket(),
                  self.time_ticket()}
        # the sites (N_FSR, 2) and the same as a list of (x, y) floats
        self._sites = self.DeclareCacheEntry(
            description="FSR sites in B",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make((np.zeros((N_FSR, 2)), [])),
                calc=self._CalcSites),
            prerequisites_of_calc=inputs)
        for name in _HELD:
            setattr(self, f"{name}_output", self.DeclareVectorOutputPort(
                name, BasicVector(2), lambda ctx, out, name=name: out.SetFromVector(
                    self._cop(ctx, name))))
        self.foot_forces_output = self.DeclareVectorOutputPort(
            "foot_forces", BasicVector(2), self._CalcFootForces)
        self.fsr_sites_output = self.DeclareVectorOutputPort(
            "fsr_sites", BasicVector(2 * N_FSR),
            lambda ctx, out: out.SetFromVector(self._sites.Eval(ctx)[0].ravel()))
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=self._period, offset_sec=0.0, update=self._Update)

    def sites(self, fsr_forces, joint_positions, quaternion_wxyz, plan, t: float
              ) -> tuple[np.ndarray, str]:
        """The 8 sites' (x, y) in B (8, 2) [m] and the support sole ("L" | "R")
        for these readings [N], encoder angles [rad] and IMU quaternion, with
        the footstep ``plan`` read at ``t`` [s] (the module doc's frame)."""
        out, support = self._site_list(fsr_forces, joint_positions, quaternion_wxyz, plan, t)
        return np.array(out), support

    def _site_list(self, fsr_forces, joint_positions, quaternion_wxyz, plan, t: float
                   ) -> tuple[list[tuple[float, float]], str]:
        """:meth:`sites` with the sites as a list of (x, y) floats."""
        f = fsr_forces.tolist() if isinstance(fsr_forces, np.ndarray) else list(fsr_forces)
        support = "L" if sum(f[0:4]) >= sum(f[4:8]) else "R"
        q = np.asarray(quaternion_wxyz, dtype=float)
        self._pose.set(self._kin, RotationMatrix(Quaternion(q / np.linalg.norm(q))),
                       joint_positions)
        X = [sole.CalcPoseInWorld(self._kin) for sole in self._soles]
        s = 0 if support == "L" else 1
        p_plan, p_s = plan.feet_positions(t)[support], X[s].translation()
        ox, oy = float(p_plan[0] - p_s[0]), float(p_plan[1] - p_s[1])
        out = []
        for k in range(2):  # X @ p per site, four at a time (the same products)
            xs, ys, _ = X[k].multiply(self._sites_foot[k]).tolist()
            out.extend((x + ox, y + oy) for x, y in zip(xs, ys, strict=True))
        return out, support

    def _CalcSites(self, context, value):
        sites, _ = self._site_list(self.fsr_forces_input.Eval(context),
                                   self.joint_positions_input.Eval(context),
                                   self.imu_orientation_input.Eval(context),
                                   self.plan_input.Eval(context),
                                   context.get_time() - self._period)
        value.set_value((np.array(sites), sites))

    def _cop(self, context, name: str) -> tuple[float, float]:
        ks = _SENSORS[name]
        f = self.fsr_forces_input.Eval(context).tolist()[ks.start:ks.stop]
        if sum(f) < self._min_load:  # no kinematics needed
            held = context.get_discrete_state(self._held_index).get_value()[_HELD[name]]
            return float(held[0]), float(held[1])
        held = context.get_discrete_state(self._held_index).get_value()[_HELD[name]]
        return weighted_cop(f, self._sites.Eval(context)[1][ks.start:ks.stop],
                            held, self._min_load)

    def _CalcFootForces(self, context, output):
        f = self.fsr_forces_input.Eval(context).tolist()
        output.SetFromVector([sum(f[0:4]), sum(f[4:8])])

    def _Update(self, context, discrete_state):
        held = np.concatenate([self._cop(context, name) for name in _HELD])
        discrete_state.set_value(self._held_index, held)
