"""ZmpReference: the live footstep plan's ZMP reference as a preview window."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from cartpush_drake.gait import FloorBelief, FootstepPlan, declare_plan_input

#: Half the window over which the hands' lead follows the drag ratio [s].
LEAN_HALF_WINDOW_S = 0.5


class ZmpReference(LeafSystem):
    """The ZMP reference over the preview window, with the friction offset.

    At time ``t`` (tick ``k = round(t/T)``) the window holds the reference of
    the plan on the ``plan`` input at ticks ``k … k+N`` plus the
    ``zmp_offset`` input (the paper's ``mu m_o Z_c / M_c`` on x, eq. 5/9; on a
    uniform slope the scheduler adds the slope's lean ``Z_c tan θ`` and load
    terms, see :func:`cartpush_drake.dynamics.zmp_offset`), beyond the plan's
    end the last value. On a route's plan (footsteps with yaw) the offset is
    in the walk's frame: at each sample k it is rotated by the plan's heading
    ψ_k (:meth:`~cartpush_drake.gait.FootstepPlan.heading`), its x along
    ``(cos ψ_k, sin ψ_k)``; the straight walk adds it as it is. On a route
    the offset's x also follows the cart's rolling drag along the heading,
    which falls on the path's arcs by the plan's drag ratio κ_k
    (:meth:`~cartpush_drake.gait.FootstepPlan.drag_ratios`): the sample's x
    is ``κ_k o_x + (κ_k − 1) o_cart``, the load's share scaled and the cart's
    own drag (``cart_drag_offset``, in the no-load offset on a straight)
    taken out as far as it falls; κ = 1 gives ``o_x``. With a map of floor
    patches (``floor``, a :class:`~cartpush_drake.gait.FloorBelief`) κ_k
    also holds the believed coefficient under the planned cart over the
    robot's mu (straight walks too): the drag grows on a rougher patch and
    the preview leans into it before the wheels reach it. The
    reference is sampled at every tick up to
    ``duration`` + N + 2 ticks once per plan (a cache entry that depends on
    the ``plan`` input only): when the planner changes the plan, the window
    follows from that tick on.

    .. pydrake_system::

        name: ZmpReference
        input_ports:
        - zmp_offset
        - plan
        - side_trim
        output_ports:
        - zmp_ref_window
        - zmp_ref
        - heading
        - offset
        - drag_lean

    Ports:
        zmp_offset: offset added to the reference (x, y) [m], world frame
            (a route's plan: along and across the plan's heading).
        plan: the footstep plan (``FootstepPlanner.plan``).
        side_trim: optional: a trim along the walk's heading while the left
            and while the right foot supports ``(t_L, t_R)`` [m]
            (``ZmpTrim.side_trim``). The window's sample k adds
            ``w_L,k t_L + (1 − w_L,k) t_R`` along the heading, ``w_L,k`` the
            plan's left-foot weight there
            (:meth:`~cartpush_drake.gait.FootstepPlan.support_phase`), times
            the drag ratio κ_k where there is one; ``offset`` holds it too.
            Unconnected: no trim.
        zmp_ref_window: ``[x_k … x_{k+N}, y_k … y_{k+N}]`` [m], size 2(N+1),
            offset included.
        zmp_ref: the plan's reference at ``t`` without offset (x, y) [m].
        heading: the plan's heading at the next tick ``k+1`` [rad], by which
            the window's sample there rotates the offset (0 on a straight walk).
        offset: the offset the window's sample at ``k+1`` holds (x, y) [m],
            world frame (the ``zmp_offset`` input as it is on a straight walk),
            the trim included.
        drag_lean: how far the planned CoM leans back along the heading at
            ``k+1`` for the turning drag, ``κ̄_f (1 − κ̄_t)(o_x + o_cart)`` [m]
            with κ̄_t the turning drag ratio and κ̄_f the floor map's
            (:meth:`lean_factor`), each averaged over ±0.5 s
            (:meth:`smoothed_drag_ratio`: the CoM moves smoothly where the
            offset steps); 0 on straights and on a straight walk. The hands
            lead by it to stay on the cart's path (``WalkingIK.hand_lead``).

    Args:
        period: control period T [s].
        n_preview: preview length N [ticks].
        duration: the longest simulated time that will be asked for [s].
        cart_drag_offset: the ZMP shift of the cart's own rolling drag on a
            straight, ``mu m_cart z_h / M_c`` [m] (0: the cart's drag is left
            in the no-load offset in turns too).
        floor: the robot's map of floor patches (None or no patches: one
            coefficient everywhere).
    """

    def __init__(self, period: float, n_preview: int, duration: float,
                 cart_drag_offset: float = 0.0, floor: FloorBelief | None = None):
        super().__init__()
        self._floor = floor if floor is not None and floor.patches else None
        self._period = period
        self._cart_drag = float(cart_drag_offset)
        self._n = n_preview
        self._t_end = duration + (n_preview + 2) * period
        self.zmp_offset_input = self.DeclareVectorInputPort("zmp_offset", 2)
        self.plan_input = declare_plan_input(self)
        self.side_trim_input = self.DeclareVectorInputPort("side_trim", 2)
        self._wl = self.DeclareCacheEntry(
            description="the plan's left-foot weight at every tick (K,)",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(np.zeros(0)),
                calc=lambda ctx, value: value.set_value(
                    self.sampled_left_weight(self.plan_input.Eval(ctx)))),
            prerequisites_of_calc={self.plan_input.ticket()})
        self._ref = self.DeclareCacheEntry(
            description="the plan's ZMP reference at every tick (K, 2)",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(np.zeros((0, 2))),
                calc=lambda ctx, value: value.set_value(
                    self.sampled(self.plan_input.Eval(ctx)))),
            prerequisites_of_calc={self.plan_input.ticket()})
        self._psi = self.DeclareCacheEntry(
            description="the plan's heading at every tick (K,), None: the straight walk",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(None),
                calc=lambda ctx, value: value.set_value(
                    self.sampled_heading(self.plan_input.Eval(ctx)))),
            prerequisites_of_calc={self.plan_input.ticket()})
        self._kappa = self.DeclareCacheEntry(
            description="the plan's drag ratio at every tick (K,), None: the straight walk",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(None),
                calc=lambda ctx, value: value.set_value(
                    self.sampled_drag_ratio(self.plan_input.Eval(ctx)))),
            prerequisites_of_calc={self.plan_input.ticket()})
        self._kappa_lean = self.DeclareCacheEntry(
            description="the hands' lead factor (K,), None: the straight walk",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(None),
                calc=lambda ctx, value: value.set_value(
                    self.lean_factor(self.plan_input.Eval(ctx)))),
            prerequisites_of_calc={self.plan_input.ticket()})
        self.zmp_ref_window_output = self.DeclareVectorOutputPort(
            "zmp_ref_window", 2 * (n_preview + 1), self._CalcWindow
        )
        self.zmp_ref_output = self.DeclareVectorOutputPort(
            "zmp_ref", 2, self._CalcRef,
            prerequisites_of_calc={self.time_ticket(), self.plan_input.ticket()}
        )
        self.heading_output = self.DeclareVectorOutputPort(
            "heading", 1, self._CalcHeading,
            prerequisites_of_calc={self.time_ticket(), self.plan_input.ticket()}
        )
        self.drag_lean_output = self.DeclareVectorOutputPort(
            "drag_lean", 1, self._CalcDragLean,
            prerequisites_of_calc={self.time_ticket(), self.plan_input.ticket(),
                                   self.zmp_offset_input.ticket()}
        )
        self.offset_output = self.DeclareVectorOutputPort(
            "offset", 2, self._CalcOffset,
            prerequisites_of_calc={self.time_ticket(), self.plan_input.ticket(),
                                   self.zmp_offset_input.ticket(),
                                   self.side_trim_input.ticket()}
        )

    def sampled_drag_ratio(self, plan: FootstepPlan) -> np.ndarray | None:
        """The ``plan``'s drag ratio at the ticks of :meth:`sampled` (K,) [-],
        times the floor map's ratio when there is one; None for the straight
        walk without a floor map."""
        if not plan.is_route and self._floor is None:
            return None

        def compute():
            kappa = self._ticks_of(plan.drag_ratios, plan)
            if self._floor is not None:
                kappa = kappa * self.sampled_floor_ratio(plan)
            kappa.flags.writeable = False
            return kappa

        return plan.memo(("drag_ratio", self._period, self._t_end, id(self)), compute)

    def _ticks_of(self, f, plan: FootstepPlan) -> np.ndarray:
        k = np.arange(int(np.floor(self._t_end / self._period + 1e-9)) + 1)
        return np.asarray(f(k * self._period), dtype=float)

    def sampled_floor_ratio(self, plan: FootstepPlan) -> np.ndarray | None:
        """The floor map's ratio (:meth:`~cartpush_drake.gait.FloorBelief.ratios`)
        at the ticks of :meth:`sampled` (K,) [-]; None without a floor map."""
        if self._floor is None:
            return None

        def compute():
            r = self._ticks_of(lambda t: self._floor.ratios(plan, t), plan)
            r.flags.writeable = False
            return r

        return plan.memo(("floor_ratio", self._period, self._t_end, id(self)), compute)

    def lean_factor(self, plan: FootstepPlan) -> np.ndarray | None:
        """``κ̄_f (1 − κ̄_t)`` at the ticks (K,) [-]: the turning drag ratio κ_t
        (:meth:`~cartpush_drake.gait.FootstepPlan.drag_ratios`) and the floor
        map's κ_f, each averaged over ±``LEAN_HALF_WINDOW_S``
        (:meth:`smoothed_drag_ratio`); None for the straight walk (no turn: the
        offset's change on a patch moves the CoM along the cart's own line)."""
        if not plan.is_route:
            return None

        def compute():
            kt = self.smoothed_drag_ratio(self._ticks_of(plan.drag_ratios, plan))
            kf = self.sampled_floor_ratio(plan)
            out = 1.0 - kt if kf is None else self.smoothed_drag_ratio(kf) * (1.0 - kt)
            out.flags.writeable = False
            return out

        return plan.memo(("lean_factor", self._period, self._t_end, id(self)), compute)

    def sampled(self, plan: FootstepPlan) -> np.ndarray:
        """The ``plan``'s reference at ticks ``0 … duration/T + N + 2`` (K, 2) [m]."""
        def compute():
            ref = plan.sampled_reference(self._period, self._t_end)
            ref.flags.writeable = False
            return ref

        return plan.memo(("zmp_reference", self._period, self._t_end), compute)

    def sampled_left_weight(self, plan: FootstepPlan) -> np.ndarray:
        """The ``plan``'s left-foot weight ``w_L`` at the ticks of :meth:`sampled`
        (K,) [-] (:meth:`~cartpush_drake.gait.FootstepPlan.support_phase`)."""
        def compute():
            wl = self._ticks_of(lambda t: [plan.support_phase(float(ti))[1] for ti in t], plan)
            wl.flags.writeable = False
            return wl

        return plan.memo(("left_weight", self._period, self._t_end), compute)

    def trims_at(self, idx: np.ndarray, trim, wl: np.ndarray,
                 heading: np.ndarray | None = None,
                 kappa: np.ndarray | None = None) -> np.ndarray:
        """The trim (len(idx), 2) [m] the window adds at the ticks ``idx``:
        ``w_L t_L + (1 − w_L) t_R`` of ``trim`` ``(t_L, t_R)`` [m] by the
        sampled left-foot weight ``wl`` (:meth:`sampled_left_weight`), times
        the drag ratio ``kappa`` unless None, along the sampled ``heading``
        unless None (else world x)."""
        w = wl[np.minimum(idx, len(wl) - 1)]
        tx = w * float(trim[0]) + (1.0 - w) * float(trim[1])
        if kappa is not None:
            tx = tx * kappa[np.minimum(idx, len(kappa) - 1)]
        if heading is None:
            return np.stack([tx, np.zeros(len(idx))], axis=-1)
        return np.stack([np.cos(heading[idx]) * tx, np.sin(heading[idx]) * tx], axis=-1)

    def _trim(self, context):
        """The ``side_trim`` input, or None (unconnected or zero: no trim)."""
        if not self.side_trim_input.HasValue(context):
            return None
        trim = self.side_trim_input.Eval(context)
        return None if not np.any(trim) else trim

    def sampled_heading(self, plan: FootstepPlan) -> np.ndarray | None:
        """The ``plan``'s heading at the ticks of :meth:`sampled` (K,) [rad];
        None for the straight walk (heading 0 throughout)."""
        if not plan.is_route:
            return None

        def compute():
            k = np.arange(int(np.floor(self._t_end / self._period + 1e-9)) + 1)
            psi = plan.headings(k * self._period)
            psi.flags.writeable = False
            return psi

        return plan.memo(("heading", self._period, self._t_end), compute)

    def offsets_at(self, idx: np.ndarray, offset, heading: np.ndarray | None = None,
                   kappa: np.ndarray | None = None) -> np.ndarray:
        """The offset (len(idx), 2) [m] the window adds at the ticks ``idx``:
        ``offset`` [m] with its x ``κ o_x + (κ − 1) o_cart`` by the sampled drag
        ratio ``kappa`` (:meth:`sampled_drag_ratio`) unless None, rotated by
        the sampled ``heading`` (:meth:`sampled_heading`) unless None."""
        ox, oy = float(offset[0]), float(offset[1])
        if heading is None and kappa is None:
            return np.broadcast_to(np.array([ox, oy]), (len(idx), 2))
        if kappa is None:
            kx = np.full(len(idx), ox)
        else:
            kk = kappa[np.minimum(idx, len(kappa) - 1)]
            kx = kk * ox + (kk - 1.0) * self._cart_drag
        if heading is None:
            return np.stack([kx, np.full(len(idx), oy)], axis=-1)
        c, s = np.cos(heading[idx]), np.sin(heading[idx])
        return np.stack([c * kx - s * oy, s * kx + c * oy], axis=-1)

    def window_at(self, ref: np.ndarray, t: float, offset=(0.0, 0.0),
                  heading: np.ndarray | None = None,
                  kappa: np.ndarray | None = None) -> np.ndarray:
        """The (N+1, 2) window at time ``t`` [s] of the sampled reference
        ``ref`` (:meth:`sampled`) with ``offset`` [m] added as
        :meth:`offsets_at` gives it."""
        k = int(round(t / self._period))
        idx = np.minimum(np.arange(k, k + self._n + 1), len(ref) - 1)
        if heading is None and kappa is None:
            return ref[idx] + np.asarray(offset)
        return ref[idx] + self.offsets_at(idx, offset, heading, kappa)

    def _CalcWindow(self, context, output: BasicVector):
        ref, t = self._ref.Eval(context), context.get_time()
        psi, kappa = self._psi.Eval(context), self._kappa.Eval(context)
        w = self.window_at(ref, t, self.zmp_offset_input.Eval(context), psi, kappa)
        trim = self._trim(context)
        if trim is not None:
            k = int(round(t / self._period))
            idx = np.minimum(np.arange(k, k + self._n + 1), len(ref) - 1)
            w = w + self.trims_at(idx, trim, self._wl.Eval(context), psi, kappa)
        output.SetFromVector(np.concatenate([w[:, 0], w[:, 1]]))

    def _CalcOffset(self, context, output: BasicVector):
        offset = self.zmp_offset_input.Eval(context)
        psi, kappa = self._psi.Eval(context), self._kappa.Eval(context)
        trim = self._trim(context)
        if psi is None and kappa is None and trim is None:
            output.SetFromVector(offset)
            return
        n = len(self._ref.Eval(context))
        k = np.array([min(int(round(context.get_time() / self._period)) + 1, n - 1)])
        out = self.offsets_at(k, offset, psi, kappa)[0]
        if trim is not None:
            out = out + self.trims_at(k, trim, self._wl.Eval(context), psi, kappa)[0]
        output.SetFromVector(out)

    def smoothed_drag_ratio(self, kappa: np.ndarray | None) -> np.ndarray | None:
        """The sampled drag ratio averaged over ±``LEAN_HALF_WINDOW_S`` about
        each tick (the ends held) [-]: the planned CoM does not jump where the
        reference's offset does, it moves over about a second around it."""
        if kappa is None:
            return None
        h = max(1, int(round(LEAN_HALF_WINDOW_S / self._period)))
        padded = np.concatenate([np.full(h, kappa[0]), kappa, np.full(h, kappa[-1])])
        c = np.concatenate([[0.0], np.cumsum(padded)])
        out = (c[2 * h + 1:] - c[:-2 * h - 1]) / (2 * h + 1)
        out.flags.writeable = False
        return out

    def _CalcDragLean(self, context, output: BasicVector):
        lean = self._kappa_lean.Eval(context)
        if lean is None:
            output.SetFromVector([0.0])
            return
        k = min(int(round(context.get_time() / self._period)) + 1, len(lean) - 1)
        ox = float(self.zmp_offset_input.Eval(context)[0])
        output.SetFromVector([lean[k] * (ox + self._cart_drag)])

    def _CalcHeading(self, context, output: BasicVector):
        psi = self._psi.Eval(context)
        if psi is None:
            output.SetFromVector([0.0])
            return
        k = min(int(round(context.get_time() / self._period)) + 1, len(psi) - 1)
        output.SetFromVector([psi[k]])

    def _CalcRef(self, context, output: BasicVector):
        ref = self._ref.Eval(context)
        k = min(int(round(context.get_time() / self._period)), len(ref) - 1)
        output.SetFromVector(ref[k])
