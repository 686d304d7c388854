"""WalkingIK: CoM plan + live footstep plan → desired joint state of the NAO's in-plant PD.

Every ``period`` (10 ms) the system computes the joint targets for the *next*
tick ``t_{k+1} = t_k + T``:

1. the planned CoM at ``t_{k+1}``, extrapolated from the preview state
   ``[x, ẋ, ẍ]`` at ``t_k`` (exact up to the jerk term, u·T³/6);
2. the sole positions of the footstep plan on the ``plan`` input
   (:class:`~cartpush_drake.systems.footstep_planner.FootstepPlanner`) at
   ``t_{k+1}`` (swing included), with the foot-force-difference control
   (FDC) height offset;
3. the torso pose: upright, yaw 0, at ``torso_height``, its (x, y) chosen by a
   fixed-point iteration so that the **whole-body** CoM, computed on a private
   kinematic context of the plant (a scratch context, not state), lands on the
   plan: ``p_torso = c_plan − δ``, ``δ = CoM(q) − p_torso``;
4. the legs by closed-form IK (:mod:`cartpush_drake.robots.leg_ik`), the arms at the
   nominal handle-holding pose plus a move of both hands along torso x by
   ``Δ(c_plan,x) − Δ(p_torso,x)`` (the arm angles for that move are tabulated
   once by damped Newton on the hand points and interpolated), so that the
   hands, and the cart, follow the CoM plan and never move backwards in a swing.

**Turning.** When a planned sole yaw (:meth:`~cartpush_drake.gait.FootstepPlan.feet_poses`
of a route's plan) is nonzero, both legs come from
:func:`~cartpush_drake.robots.turn_ik.legs_ik_coupled` (the one HipYawPitch
motor of both legs), whose torso yaw ψ_T sets the floating base's quaternion
of the CoM computation; the fixed-point iteration on the torso's world x, y is
the same. The arm angles, relative to the torso, are unchanged, so the hands
keep the handle pose in the torso frame and turn with it: the yaw couple of
the two hands' ball constraints steers the cart. Their move is along torso x
by ``δ·(cos ψ_T, sin ψ_T) − δ_0,x`` (δ = CoM − torso in world, δ_0 its value
at t = 0, when ψ_T = 0), which is the expression above at ψ_T = 0: δ turns
with the robot, δ_0 was taken along the start heading; plus the ``hand_lead``
input, by which the planned CoM leans back in a turn for the cart's falling
drag (``ZmpReference.drag_lean``), so that the cart keeps to its path. With every yaw exactly 0
the legs come from ``leg_ik`` as before (bit for bit).

**Steering the cart on a route.** The hands' ball constraints pass no
lateral force, so the cart turns only by the yaw couple of the two hands'
pushes; under a heavy load the arms (position-controlled servos) give way to
it and the cart's heading lags the feet's, the more the heavier the load
(``benchmarks/RESULTS.md``). With the optional ``handle_yaw`` input (the
measured yaw of the handle relative to the feet,
:class:`~cartpush_drake.systems.kinematic_com.KinematicCom`'s, from the
encoders) the hands move apart along torso x on a route's plan:
``u = k_p e + ∫ k_i e dt`` (the integral and u clamped to ``steer_limit``),
``e = −handle_yaw`` (the plan turns the cart and the feet as one rigid pair:
the handle square to the feet), the left hand by ``−(w/2) tan u``, the right
by ``+(w/2) tan u`` (w the hand points' distance at the handle-holding pose),
which yaws the handle by u relative to the torso. The integral takes out
the servos' steady give. Off on a straight walk's plan (bit for bit) and
with the input unconnected.

The ``desired_state`` output is a first-order hold between the targets of
``t_k`` and ``t_{k+1}``: ``q_d(t) = q_k + (t − t_k)/T·(q_{k+1} − q_k)``,
``v_d = (q_{k+1} − q_k)/T``. The plant samples it at every plant step; it is a
single vector affine combination (holding the targets for the whole tick
instead would move the ZMP by millimetres).

FDC (Kajita et al. 2010, the second experiment's form): with ``w_L`` the plan's
left-foot weight, ``ΔF_d = (2 w_L − 1)(F_L + F_R)`` and
``Δz ← Δz + T (K ((F_L − F_R) − ΔF_d) − Δz/τ)``, clipped to ``±limit``; the left
sole target is raised by ``Δz/2`` and the right one lowered by ``Δz/2``. It
acts on the vertical load sharing only, so it cannot integrate away the
sagittal ZMP offset the load causes. ``F_L, F_R`` are the measured FSR sums.
The loop sees the FSRs one tick late and acts through the first-order hold:
K = 5e-4 m/(N·s) (the second experiment's value) made the standing robot rock
from foot to foot (0 ↔ 120 N within 0.1 s); 2e-4 is stable and keeps the
feet from slipping (≤ 0.1 mm per stance in 30 s walks, bench_walk.py).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, ModelInstanceIndex
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from cartpush_drake.gait import declare_plan_input
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.leg_ik import LEG_JOINTS, leg_ik
from cartpush_drake.robots.turn_ik import LEG_JOINTS_YAW, legs_ik_coupled

#: Arm joints moved by the hand x-tracking, per side.
_ARM_TRACK_JOINTS = ("ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll")


@dc.dataclass
class WalkingIKConfig:
    """Parameters of :class:`WalkingIK`.

    Args:
        torso_height: torso origin above the sole plane [m] (0.3128 is the
            stand of hip −0.45, knee 0.9, ankle −0.45 rad).
        com_iterations: fixed-point iterations of the whole-body CoM correction
            per tick (0: the torso, not the CoM, follows the plan).
        shoulder_pitch: L/RShoulderPitch of the handle-holding pose [rad].
        shoulder_roll: outward shoulder roll [rad] (mirrored right).
        elbow_yaw: elbow yaw [rad] (mirrored right).
        elbow_roll: elbow bend magnitude [rad] (≥ 0.0349, the joint limit); bent
            so that the hands can move forward relative to the torso (a
            straight arm cannot extend: the hand tracking would be singular).
        hands_follow_com: move the hands along x with the CoM plan.
        fdc_gain: FDC gain K [m/(N·s)]; 0 disables the FDC.
        fdc_leak: FDC leak time constant τ [s].
        fdc_limit: FDC height-offset limit [m].
        steer_gain_p: on a route, with the ``handle_yaw`` input: the
            proportional gain of the cart's steering correction [-] (see
            :class:`WalkingIK`); 0.5 answers half a lag at once.
        steer_gain_i: its integral gain [1/s]; 2/s builds a correction of the
            lag within half a second (two thirds of a step period), slower
            than the 10 ms tick and the servos. Both set by hand, first try,
            not tuned on a benchmark.
        steer_limit: the largest correction [rad]; 0.25 rad spreads the
            hands by ±(w/2)·tan 0.25 ≈ ±13 mm, inside the ±30 mm of the arm
            table with the hands' CoM-following move.
    """

    torso_height: float = 0.3128  # [m]
    com_iterations: int = 2
    shoulder_pitch: float = 0.95  # [rad]
    shoulder_roll: float = 0.0  # [rad]
    elbow_yaw: float = 0.0  # [rad]
    elbow_roll: float = 0.7  # [rad]
    hands_follow_com: bool = True
    fdc_gain: float = 2e-4  # [m/(N·s)]
    fdc_leak: float = 0.1  # [s]
    fdc_limit: float = 0.005  # [m]
    steer_gain_p: float = 0.5  # [-]
    steer_gain_i: float = 2.0  # [1/s]
    steer_limit: float = 0.25  # [rad]


class WalkingIK(LeafSystem):
    """Desired ``[q; v]`` of the NAO actuators for the walking pattern.

    .. pydrake_system::

        name: WalkingIK
        input_ports:
        - com_plan
        - foot_forces
        - plan
        - hand_lead
        - handle_yaw
        output_ports:
        - desired_state
        - torso_target
        - feet_target
        - fdc_offset
        - torso_yaw
        - steer

    Ports:
        com_plan: the preview plan ``[x, ẋ, ẍ, y, ẏ, ÿ]`` (m, m/s, m/s²), world.
        foot_forces: measured vertical foot forces ``[F_L, F_R]`` [N] (the FSR
            sums); only the FDC uses it. Leave it unconnected with
            ``fdc_gain = 0``.
        plan: the footstep plan (``FootstepPlanner.plan``): the feet
            trajectories and the support weights.
        hand_lead: optional: a further move of both hands along torso x at
            ``t_{k+1}`` [m] (``ZmpReference.drag_lean``: in a turn the planned
            CoM leans back for the falling drag while the cart keeps to its
            path); unconnected: 0.
        handle_yaw: optional: the measured yaw of the handle relative to the
            feet [rad] (``KinematicCom.handle_yaw``), for the steering
            correction on a route; unconnected: none.
        desired_state: ``[q_d; v_d]`` in the NAO's JointActuatorIndex order
            (rad, rad/s), first-order hold inside the tick, for
            ``plant.get_desired_state_input_port(nao)``.
        torso_target: the commanded torso origin at ``t_{k+1}`` (world) [m].
        feet_target: commanded soles ``[p_L; p_R]`` at ``t_{k+1}`` (world,
            FDC included) [m].
        fdc_offset: the FDC height offset Δz [m].
        torso_yaw: the torso's yaw about world z at ``t_{k+1}`` [rad]: the
            coupled legs' (0 on the straight walk).
        steer: the steering correction u at ``t_{k+1}`` [rad] (0 without it).

    Args:
        plant: the finalized plant holding the NAO (only a private context of
            it is used, for kinematics).
        nao: the NAO model instance.
        config: the parameters above.
        initial_com: planned CoM (x, y) at t = 0 [m] (the PreviewController's).
        period: control period T [s].
        initial_feet: the sole positions ``{"L": (x, y, z), "R": (x, y, z)}``
            at t = 0 in world [m]: the plan's at t = 0
            (``FootstepPlanner.initial_plan.feet_positions(0.0)``), the pose
            the plant starts in.
    """

    def __init__(self, plant: MultibodyPlant, nao: ModelInstanceIndex,
                 config: WalkingIKConfig, initial_com=(0.0, 0.0), period: float = 0.01,
                 *, initial_feet: dict):
        super().__init__()
        self._plant = plant
        self._nao = nao
        self._config = config
        self._T = float(period)
        self._kin = plant.CreateDefaultContext()  # scratch kinematics context
        self._torso = plant.GetBodyByName(nao_model.TORSO_BODY, nao)
        self._nq_nao = plant.num_positions(nao)
        # index maps: joint name -> position in the NAO's instance q vector
        q_start = min(plant.get_joint(j).position_start()
                      for j in plant.GetJointIndices(nao)
                      if plant.get_joint(j).num_positions() > 0)
        self._qi = {name: plant.GetJointByName(name, nao).position_start() - q_start
                    for name in nao_model.JOINT_NAMES}
        actuators = [plant.get_joint_actuator(i)
                     for i in plant.GetJointActuatorIndices(nao)]
        self._act_qi = np.array([self._qi[a.joint().name()] for a in actuators])
        self._nu = len(actuators)
        self._leg_qi = {s: np.array([self._qi[n] for n in LEG_JOINTS[s]])
                        for s in "LR"}
        self._leg6_qi = {s: np.array([self._qi[n] for n in LEG_JOINTS_YAW[s]])
                         for s in "LR"}
        arm = [f"{s}{j}" for s in "LR" for j in _ARM_TRACK_JOINTS]
        self._arm_qi = np.array([self._qi[n] for n in arm])
        # nominal instance positions: the arm pose, legs filled per tick
        angles = nao_model.nominal_joint_angles(
            shoulder_pitch=config.shoulder_pitch,
            shoulder_roll=config.shoulder_roll, elbow_yaw=config.elbow_yaw,
            elbow_roll=config.elbow_roll)
        q_nom = np.zeros(self._nq_nao)
        q_nom[0] = 1.0  # identity quaternion (w, x, y, z)
        for name, value in angles.items():
            q_nom[self._qi[name]] = value
        self._q_nom = q_nom
        self._arm_grid, self._arm_table = self._hand_track_table()
        # t = 0 solution (also the plant's initial pose, see initial_positions)
        c0 = np.asarray(initial_com, dtype=float)
        self._c0x = float(c0[0])
        feet0 = {s: np.array(initial_feet[s], dtype=float) for s in "LR"}
        delta = np.zeros(2)
        self._p_torso0_x = 0.0
        for _ in range(max(6, config.com_iterations)):  # converge fully at t = 0
            q0, delta, p_t = self._solve(c0, feet0, delta, dz=0.0, hand_dx=0.0)
        self._p_torso0_x = float(p_t[0])
        q0, delta, p_t = self._solve(c0, feet0, delta, dz=0.0, hand_dx=0.0)
        self._delta0 = c0 - p_t[:2]  # CoM − torso at t = 0 (the turning hands' origin)
        self._q0_instance = q0
        qa0 = q0[self._act_qi]
        # the hand points' half distance at the handle-holding pose (steering)
        plant.SetPositions(self._kin, nao, q_nom)
        h_l, h_r = (plant.GetFrameByName(n_, nao).CalcPoseInWorld(self._kin).translation()
                    for n_ in (nao_model.LEFT_HAND, nao_model.RIGHT_HAND))
        self._half_w = 0.5 * float(np.hypot(*(h_l - h_r)[:2]))
        # state: [q_prev (nu), q_next (nu), t_k, delta (2), dz, torso (3), feet (6),
        #         torso yaw, steering integral, steering correction]
        self._i_prev = slice(0, self._nu)
        self._i_next = slice(self._nu, 2 * self._nu)
        self._i_t = 2 * self._nu
        self._i_delta = slice(2 * self._nu + 1, 2 * self._nu + 3)
        self._i_dz = 2 * self._nu + 3
        self._i_torso = slice(2 * self._nu + 4, 2 * self._nu + 7)
        self._i_feet = slice(2 * self._nu + 7, 2 * self._nu + 13)
        self._i_yaw = 2 * self._nu + 13
        self._i_steer_i = 2 * self._nu + 14
        self._i_steer = 2 * self._nu + 15
        x0 = np.concatenate([qa0, qa0, [0.0], delta, [0.0], p_t,
                             feet0["L"], feet0["R"], [0.0, 0.0, 0.0]])
        self._state_index = self.DeclareDiscreteState(x0)
        self.com_plan_input = self.DeclareVectorInputPort("com_plan", 6)
        self.foot_forces_input = self.DeclareVectorInputPort("foot_forces", 2)
        self.plan_input = declare_plan_input(self)
        self.hand_lead_input = self.DeclareVectorInputPort("hand_lead", 1)
        self.handle_yaw_input = self.DeclareVectorInputPort("handle_yaw", 1)
        ticket = {self.discrete_state_ticket(self._state_index)}
        # [q_prev, q_next − q_prev, (q_next − q_prev)/T, t_k]: once per tick,
        # for the desired state the plant reads at every step
        self._ramp = self.DeclareCacheEntry(
            description="desired-state ramp",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(np.zeros(3 * self._nu + 1)),
                calc=self._CalcRamp),
            prerequisites_of_calc=ticket)
        self.desired_state_output = self.DeclareVectorOutputPort(
            "desired_state", BasicVector(2 * self._nu), self._CalcDesired,
            {self.time_ticket()} | ticket)
        self.torso_target_output = self.DeclareVectorOutputPort(
            "torso_target", 3, self._CalcTorso, ticket)
        self.feet_target_output = self.DeclareVectorOutputPort(
            "feet_target", 6, self._CalcFeet, ticket)
        self.fdc_offset_output = self.DeclareVectorOutputPort(
            "fdc_offset", 1, self._CalcDz, ticket)
        self.torso_yaw_output = self.DeclareVectorOutputPort(
            "torso_yaw", 1, self._CalcYaw, ticket)
        self.steer_output = self.DeclareVectorOutputPort(
            "steer", 1,
            lambda ctx, out: out.SetFromVector([self._state(ctx)[self._i_steer]]), ticket)
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=self._T, offset_sec=0.0, update=self._Update)

    # ---- public helpers -----------------------------------------------------
    @property
    def config(self) -> WalkingIKConfig:
        """The parameters."""
        return self._config

    def initial_positions(self) -> np.ndarray:
        """The NAO instance positions (quaternion wxyz, xyz, joints) at t = 0.

        Set the plant to this pose so that the PD starts without a jump; the
        whole-body CoM is then at ``initial_com``.
        """
        return self._q0_instance.copy()

    def solve(self, com_xy, feet: dict, *, dz: float = 0.0,
              iterations: int | None = None, yaws: dict | None = None,
              hand_lead: float = 0.0):
        """The IK of one tick, for tests: ``(q_instance, delta, p_torso)``.

        Args:
            com_xy: the planned whole-body CoM (x, y) [m].
            feet: sole positions ``{"L": p, "R": p}`` in world [m].
            dz: the FDC offset [m].
            iterations: fixed-point iterations from δ = 0 (default 10; the
                system itself warm-starts δ from the previous tick).
            yaws: the soles' yaws ``{"L": ψ_L, "R": ψ_R}`` about world z
                [rad] (None or all 0: the straight IK).
            hand_lead: the ``hand_lead`` input's move of the hands [m].
        """
        n = 10 if iterations is None else iterations
        delta = np.zeros(2)
        com_xy = np.asarray(com_xy, dtype=float)
        q, p_t = None, None
        if yaws is not None and (yaws["L"] != 0.0 or yaws["R"] != 0.0):
            for _ in range(max(1, n)):
                q, delta, p_t, _ = self._solve_yaw(com_xy, feet, yaws, delta, dz,
                                                   hand_lead)
            return q, delta, p_t
        for _ in range(max(1, n)):
            hand_dx = self._hand_dx(com_xy, delta)
            if hand_lead != 0.0 and self._config.hands_follow_com:
                hand_dx += hand_lead
            q, delta, p_t = self._solve(com_xy, feet, delta, dz, hand_dx)
        if n == 0:
            q, _, p_t = self._solve(com_xy, feet, np.zeros(2), dz, 0.0)
        return q, delta, p_t

    def whole_body_com(self, q_instance) -> np.ndarray:
        """Whole-body CoM [m] of the NAO at the instance positions ``q_instance``."""
        self._plant.SetPositions(self._kin, self._nao, q_instance)
        return self._plant.CalcCenterOfMassPositionInWorld(self._kin, [self._nao])

    # ---- internals ----------------------------------------------------------
    def _hand_track_table(self, half_range: float = 0.03, n: int = 61):
        """Arm angles that move both hands along torso x by dx, tabulated.

        For dx on a grid over ``±half_range`` [m] the 4 tracking joints of each
        arm are solved (damped Newton on the hand point, continuation from the
        nominal pose) so that the hand point moves by (dx, 0, 0) in the torso
        frame. Returns ``(dx_grid, angles)`` with angles (n, 8); the tick
        interpolates it linearly (an exact 1-D family, no Jacobian per tick).
        Where the arm cannot reach (a straight elbow), the table holds the last
        reachable angles.
        """
        plant, ctx = self._plant, self._kin
        T = self._torso.body_frame()
        grid = np.linspace(-half_range, half_range, n)
        table = np.zeros((n, len(self._arm_qi)))
        for k, (side, hand) in enumerate((("L", nao_model.LEFT_HAND),
                                          ("R", nao_model.RIGHT_HAND))):
            frame = plant.GetFrameByName(hand, self._nao)
            names = [f"{side}{j}" for j in _ARM_TRACK_JOINTS]
            cols = [plant.GetJointByName(n_, self._nao).velocity_start()
                    for n_ in names]
            qi = self._arm_qi[4 * k:4 * k + 4]
            plant.SetPositions(ctx, self._nao, self._q_nom)
            p0 = frame.CalcPose(ctx, T).translation()
            mid = n // 2
            for order in (range(mid, n), range(mid, -1, -1)):
                q = self._q_nom.copy()
                reachable = True
                for i in order:
                    if reachable:
                        target = p0 + [grid[i], 0.0, 0.0]
                        q_try = q.copy()
                        for _ in range(50):
                            plant.SetPositions(ctx, self._nao, q_try)
                            err = target - frame.CalcPose(ctx, T).translation()
                            if np.abs(err).max() < 1e-10:
                                break
                            J = plant.CalcJacobianTranslationalVelocity(
                                ctx, JacobianWrtVariable.kV, frame, np.zeros(3), T,
                                T)[:, cols]
                            q_try[qi] += J.T @ np.linalg.solve(
                                J @ J.T + 1e-8 * np.eye(3), err)
                        ok = (np.abs(err).max() < 1e-6
                              and np.abs(q_try[qi] - q[qi]).max() < 0.2)
                        if ok:
                            q = q_try
                        else:
                            reachable = False
                    table[i, 4 * k:4 * k + 4] = q[qi]
        return grid, table

    def _hand_dx(self, com_xy, delta) -> float:
        if not self._config.hands_follow_com:
            return 0.0
        p_tx = com_xy[0] - delta[0]
        return (com_xy[0] - self._c0x) - (p_tx - self._p_torso0_x)

    def _solve(self, com_xy, feet, delta, dz, hand_dx, spread: float = 0.0):
        """One fixed-point step: returns (q_instance, new delta, p_torso);
        ``spread``: the left hand ``spread`` [m] back, the right forward."""
        p_t = np.array([com_xy[0] - delta[0], com_xy[1] - delta[1],
                        self._config.torso_height])
        q = self._q_nom.copy()
        q[4:7] = p_t
        tx, ty, tz = p_t.tolist()
        for s, half in (("L", 0.5 * dz), ("R", -(0.5 * dz))):
            x, y, z = (float(v) for v in feet[s][:3])
            # the sole (its z moved by ±dz/2) in the torso frame, as floats
            q[self._leg_qi[s]] = leg_ik((x - tx, y - ty, (z + half) - tz), s)
        if hand_dx != 0.0 or spread != 0.0:
            q[self._arm_qi] = self._arm_angles(hand_dx, spread)
        self._plant.SetPositions(self._kin, self._nao, q)
        com = self._plant.CalcCenterOfMassPositionInWorld(self._kin, [self._nao])
        return q, com[:2] - p_t[:2], p_t

    def _arm_angles(self, hand_dx: float, spread: float = 0.0) -> np.ndarray:
        """The tracking arm angles that move both hands by ``hand_dx`` [m] along
        torso x: the tabulated family, interpolated linearly (clamped to its
        range); with ``spread`` [m] the left hand by ``hand_dx − spread``, the
        right by ``hand_dx + spread``."""
        if spread != 0.0:
            left = self._arm_angles(hand_dx - spread)
            right = self._arm_angles(hand_dx + spread)
            return np.concatenate([left[:4], right[4:]])
        g, tab = self._arm_grid, self._arm_table
        x = min(max(hand_dx, g[0]), g[-1])
        i = min(int((x - g[0]) / (g[1] - g[0])), len(g) - 2)
        f = (x - g[i]) / (g[1] - g[0])
        return tab[i] + f * (tab[i + 1] - tab[i])

    def _solve_yaw(self, com_xy, feet, yaws, delta, dz, lead: float = 0.0,
                   spread: float = 0.0):
        """One fixed-point step with yawed soles (the coupled legs), the hands
        ``lead`` [m] further along torso x (and ``spread`` as in :meth:`_solve`):
        returns (q_instance, new delta, p_torso, torso yaw)."""
        p_t = np.array([com_xy[0] - delta[0], com_xy[1] - delta[1],
                        self._config.torso_height])
        q = self._q_nom.copy()
        q[4:7] = p_t
        p_l = np.array(feet["L"][:3], dtype=float)
        p_r = np.array(feet["R"][:3], dtype=float)
        p_l[2] += 0.5 * dz
        p_r[2] -= 0.5 * dz
        sol = legs_ik_coupled(p_l, float(yaws["L"]), p_r, float(yaws["R"]), p_t,
                              check_limits=False, straighten=True)  # as leg_ik: the
        # plant's limits bind, a sole beyond reach is met with the knee straight
        psi = sol.torso_yaw
        q[0:4] = (np.cos(0.5 * psi), 0.0, 0.0, np.sin(0.5 * psi))
        q[self._leg6_qi["L"]] = sol.left
        q[self._leg6_qi["R"]] = sol.right
        if self._config.hands_follow_com:
            # δ along the torso's x now, less δ_0 along its x at t = 0 (ψ = 0):
            # δ turns with the robot, δ_0 does not
            hand_dx = float(delta[0] * np.cos(psi) + delta[1] * np.sin(psi)
                            - self._delta0[0]) + lead
            q[self._arm_qi] = self._arm_angles(hand_dx, spread)
        self._plant.SetPositions(self._kin, self._nao, q)
        com = self._plant.CalcCenterOfMassPositionInWorld(self._kin, [self._nao])
        return q, com[:2] - p_t[:2], p_t, psi

    def _state(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state_index).get_value()

    def _CalcRamp(self, context, value):
        s = self._state(context)
        a = s[self._i_prev]
        d = s[self._i_next] - a
        value.set_value(np.concatenate([a, d, d / self._T, [s[self._i_t]]]))

    def _CalcDesired(self, context, output):
        r, n = self._ramp.Eval(context), self._nu
        f = (context.get_time() - r[-1]) / self._T
        f = 0.0 if f < 0.0 else (1.0 if f > 1.0 else f)
        out = output.get_mutable_value()
        out[:n] = r[:n] + f * r[n:2 * n]
        out[n:] = r[2 * n:3 * n]

    def _CalcTorso(self, context, output):
        output.SetFromVector(self._state(context)[self._i_torso])

    def _CalcFeet(self, context, output):
        output.SetFromVector(self._state(context)[self._i_feet])

    def _CalcDz(self, context, output):
        output.SetFromVector([self._state(context)[self._i_dz]])

    def _CalcYaw(self, context, output):
        output.SetFromVector([self._state(context)[self._i_yaw]])

    def _Update(self, context, discrete_state):
        c = self._config
        T = self._T
        t = context.get_time()
        s = self._state(context).copy()
        X = self.com_plan_input.Eval(context)
        com = np.array([X[0] + T * X[1] + 0.5 * T * T * X[2],
                        X[3] + T * X[4] + 0.5 * T * T * X[5]])
        t1 = t + T
        plan = self.plan_input.Eval(context)
        yaws = None
        if plan.is_route:
            poses = plan.feet_poses(t1)
            feet = {side: pose[:3] for side, pose in poses.items()}
            if poses["L"][3] != 0.0 or poses["R"][3] != 0.0:
                yaws = {side: float(pose[3]) for side, pose in poses.items()}
        else:
            feet = plan.feet_positions(t1)
        dz = s[self._i_dz]
        if c.fdc_gain > 0.0:
            f = self.foot_forces_input.Eval(context)
            _, w_l = plan.support_phase(t)
            err = (f[0] - f[1]) - (2.0 * w_l - 1.0) * (f[0] + f[1])
            dz += T * (c.fdc_gain * err - dz / c.fdc_leak)
            dz = min(max(dz, -c.fdc_limit), c.fdc_limit)
        delta = s[self._i_delta].copy()
        lead = float(self.hand_lead_input.Eval(context)[0]) \
            if self.hand_lead_input.HasValue(context) else 0.0
        steer_i, steer = s[self._i_steer_i], 0.0
        if plan.is_route and self.handle_yaw_input.HasValue(context):
            steer_i, steer = self.steering(steer_i,
                                           float(self.handle_yaw_input.Eval(context)[0]))
        spread = self._half_w * math.tan(steer) if steer != 0.0 else 0.0
        q, p_t, psi = None, None, 0.0
        for _ in range(max(1, c.com_iterations)):
            if yaws is None:
                hand_dx = self._hand_dx(com, delta)
                if lead != 0.0 and self._config.hands_follow_com:
                    hand_dx += lead
                q, delta_new, p_t = self._solve(com, feet, delta, dz, hand_dx, spread)
            else:
                q, delta_new, p_t, psi = self._solve_yaw(com, feet, yaws, delta, dz, lead,
                                                         spread)
            if c.com_iterations > 0:
                delta = delta_new
        s[self._i_prev] = s[self._i_next]
        s[self._i_next] = q[self._act_qi]
        s[self._i_t] = t
        s[self._i_delta] = delta
        s[self._i_dz] = dz
        s[self._i_torso] = p_t
        s[self._i_feet] = np.concatenate([feet["L"] + [0.0, 0.0, 0.5 * dz],
                                          feet["R"] - [0.0, 0.0, 0.5 * dz]])
        s[self._i_yaw] = psi
        s[self._i_steer_i] = steer_i
        s[self._i_steer] = steer
        discrete_state.set_value(self._state_index, s)

    def steering(self, integral: float, handle_yaw: float) -> tuple[float, float]:
        """One tick of the steering correction (see the class doc): the new
        integral and the correction u [rad], from the last integral [rad] and
        the measured ``handle_yaw`` [rad]."""
        c = self._config
        e = -handle_yaw
        lim = c.steer_limit
        integral = min(max(integral + self._T * c.steer_gain_i * e, -lim), lim)
        return integral, min(max(c.steer_gain_p * e + integral, -lim), lim)
