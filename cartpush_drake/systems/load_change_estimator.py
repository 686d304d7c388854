"""LoadChangeEstimator: loads that come and go at any time, detected and estimated step by step."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import LeafSystem

from cartpush_drake.estimation import (
    WholeStepMeans,
    along_heading,
    calibrated_mass,
    plan_pauses,
    sample_weight,
    step_is_right,
)
from cartpush_drake.gait import FloorBelief, declare_plan_input

if TYPE_CHECKING:  # the config is the mass estimator's; no import at run time
    from cartpush_drake.systems.mass_estimator import MassEstimatorConfig

#: How far along its heading the cart may be from where the hands place it,
#: for a step to count as one at a patch's edge [m].
EDGE_MARGIN_M = 0.015

# Layout of the segment state: the whole steps since the last change, in the
# step variable x (N before the empty-cart level is known, kg after), and the
# last step that joined untested (its x, and its side while it is the latest
# step: 1 even, 2 odd, 0 none), the walk's provisional first step and, with
# ``provisional_steps`` 2, its second (each: its x and side while it is in the
# segment), and the pending step of the pair test (its side while it is the
# latest tested step and lay beyond the pair threshold, 0 none; its x, its
# deviation from the level, the scatter sigma it was tested with, its push
# [N], planned acceleration [m/s²] and floor term [m/s²]), and a continuation
# found on a disturbed step while it is provisional (its x and side).
(_N, _SUM_X, _FIRST_X, _TENTATIVE, _SIGN, _AGE, _SUM_X2, _N_ODD, _SUM_ODD,
 _UNTESTED_X, _UNTESTED_LAST, _PROV_X, _PROV_SIDE, _PROV2_X, _PROV2_SIDE,
 _PEND_SIDE, _PEND_X, _PEND_DEV, _PEND_SIGMA, _PEND_PUSH, _PEND_ACC, _PEND_FD,
 _BLEND_X, _BLEND_SIDE) = range(24)
#: Size of the segment state vector.
SEGMENT_SIZE = 24
# Layout of the reference state: the empty-cart push B [N], whether it is
# known, and the pooled step scatter of finished segments (sum of squared
# deviations [N²], degrees of freedom), and the last segment's odd-minus-even
# step offset [N] (a lopsided walk), whether it is known.
_B, _KNOWN, _POOL_SS, _POOL_DF, _SIDE, _SIDE_KNOWN = range(6)
# Layout of the output state.
_MASS, _COUNT, _CHANGES, _CHANGE_TIME = range(4)


class LoadChangeEstimator(LeafSystem):
    """Eq. (3) on a piecewise-constant load, with a change detector on the push.

    The observer's push ``F`` and the controller's planned CoM acceleration
    ``ẍ`` (the hands, and so the cart, follow the CoM plan) are averaged over
    each whole step of the plan (a step's mean cancels the gait's own ripple).
    With the cart's own mass ``m_c`` and the empty-cart push ``B`` (its
    friction plus the observer's bias), a step's load is eq. (3),

        x = (F̄ − m_c ẍ̄ − B) / (mu g cos θ + g sin θ + ẍ̄)    [kg];

    before ``B`` is known (no calibration, no change yet) a step's variable is
    the push itself, ``x = F̄ − m_c ẍ̄`` [N]. The steps since the last change
    form the current *segment*, whose mean is the current level. A finished
    step is then one of (threshold ``h = change_threshold_kg``, or that load's
    friction ``h · mu g`` while x is a push):

    * **a change**: it differs from the level by more than ``h`` (or, with
      ``change_sigma_factor`` k > 0, by more than k standard deviations of
      the steps about their levels, pooled over the segments so far (or of
      the current segment's steps alone, from 3 on, if larger), when that is
      larger: a walk noisier than ``h`` assumes, e.g. with gearbox play, must
      not make every unusual step a change). Without a
      calibration the level before the first change is the empty cart's ``B``.
      A new segment starts with this step; the change counter counts it.
      Without a calibration, a step *below* the level before the first
      change is not a change: the cart's empty push is the lowest level it
      shows, so the steps so far were the start-up (the cart leaving rest)
      or a load already on, and the level restarts with this step.
      With ``change_per_side`` the scatter is taken about each side's own
      mean (a lopsided walk's left-right offset is not noise), and while
      that offset is not yet known a step of a side the level has no step
      of yet is not tested: it joins the level. If the very next step is a
      change, that untested step is taken out of the level again (it may
      have held the change in part: a load put on during it).
    * With ``first_step_provisional`` the walk's first (used) step is in the
      level only until a tested step of its own side joins it: the start-up
      (the cart leaving rest, casters swinging round) pushes unlike the walk,
      but when a change comes before that, the first step is the only level
      there is (a load put on in the first steps).
    * **a continuation of the change**: the new segment still has only its
      first step, and this step lies beyond it, in the change's direction, by
      more than ``h/2``: the first step held the change only in part (a load
      put on mid-step, or ramped). The segment restarts with this step; it is
      not a new change.
    * **more of the same level**: it joins the segment.

    A step during which the controller was blending a new mass in (the
    ``compensating`` input was 1 at one of its ticks) is *disturbed*: the
    robot's own compensation moves the cart and so the push. It is left out
    (neither a change nor part of the level), unless it is the step right
    after a change and a continuation of it (the compensation has only just
    begun then); such a continuation is the change's last (the next steps
    of the blend are left out), so that the compensation's own transient
    cannot extend the change step after step.

    After every change, continuation and the first ``window_steps`` steps of a
    segment the estimate (the segment's mean x, clamped to the table) is
    published (the count increments; the gain scheduler acts on new counts).
    With ``publish_confirmed`` the step of a change is not published itself:
    the next step publishes, a continuation (its own value: the change came
    during the step before, so this one held it whole, unless the load is
    still ramping in) or a step that joins the change's segment (the mean
    of both), so that what the scheduler acts on is a whole step's load and
    not the part of a step the load was on for.
    With a calibration (``baseline``) ``B`` is known from the start and the
    first segment gives the absolute load (a cart that starts loaded); a first
    step more than ``h`` from 0 kg counts as a change.

    .. pydrake_system::

        name: LoadChangeEstimator
        input_ports:
        - force_estimate
        - com_plan
        - compensating
        - sample_weight
        - plan
        - hand_position
        output_ports:
        - mass_estimate
        - estimate_count
        - change_count
        - change_time
        - baseline_known

    Ports:
        force_estimate: the push (F_x, F_y) [N]; only x is used.
        com_plan: the preview controller's ``[x, ẋ, ẍ, y, ẏ, ÿ]``; only ẍ
            is used.
        hand_position: the measured hands' midpoint (x, y) [m]
            (``KinematicCom.hand_position``; optional: with a floor map it
            places the cart, unconnected the plan does).
        compensating: 1 while the gain scheduler blends a new mass in (its
            ``ramping`` output), else 0.
        sample_weight: the weight w in [0, 1] of this tick's samples [-]
            (optional: unconnected, every sample weighs 1). A step's means are
            weighted, ``Σ w F / Σ w``; a step with ``Σ w`` below
            ``min_step_weight`` times its number of samples is skipped (as if
            it had no samples: neither a change nor part of a level).
        plan: the footstep plan (``FootstepPlanner.plan``): its step
            boundaries and stops (``stand_pauses``), read at every tick,
            delimit the whole steps.
        mass_estimate: the latest load estimate [kg] (0 until the first),
            mapped through ``config.mass_calibration`` when it has pairs.
        estimate_count: how many estimates were published so far.
        change_count: how many changes were detected so far.
        change_time: the time of the last detected change [s] (NaN before).
        baseline_known: 1 once the empty-cart push is known, else 0.

    Args:
        config: the estimator parameters (``mode: changes``).
        period: update period [s].
        baseline: the empty-cart ``(B [N], ā [m/s²])`` of a calibration
            (ā is not used).
        cart_mass: the cart's own rolling mass m_c [kg].
        hand_to_cart: the cart frame's distance ahead of the hands' midpoint
            along the heading [m] (the handle's place on the cart).
        floor: the robot's map of floor patches (a
            :class:`~cartpush_drake.gait.FloorBelief`; None or no patches: mu
            everywhere). A step's coefficient ``mu_k`` is then the map's mean
            under the cart over the step's ticks, the cart placed where the
            robot measures its hands (``hand_position``, from the encoders
            and the FSRs) and ``hand_to_cart`` ahead of them along the plan's
            heading: the cart leads the footstep plan by the compensation's
            lean, so the plan's own cart pose
            (:meth:`~cartpush_drake.gait.FloorBelief.cart_poses`, the
            fallback with ``hand_position`` unconnected) puts a patch's edge
            under the wheels up to a step late. A step in which the believed
            coefficient changes under the cart placed within
            :data:`EDGE_MARGIN_M` of there (a wheel crossing a patch's edge,
            or close to it) is not judged, as a step of the compensation's
            transient is not: the drag's rise spreads over the step, the
            observer lags it and the cart's place is known to about a
            centimetre; nor is the step after it (the push settles on the
            new floor). Eq. (3) reads
            ``x = (F̄ − m_c ẍ̄ − B − m_c g cos θ (mu_k − mu)) /
            (mu_k g cos θ + g sin θ + ẍ̄)``: ``B`` stays the empty cart's push
            at ``mu`` (before it is known, the push is taken to ``mu`` by the
            cart's own term alone: the walk is assumed to start empty), so a
            patch is not a change of the load.
    """

    def __init__(self, config: MassEstimatorConfig, period: float = 0.01,
                 baseline: tuple[float, float] | None = None, cart_mass: float = 0.0,
                 floor: FloorBelief | None = None, hand_to_cart: float = 0.0):
        super().__init__()
        config.validate()
        self._hand_to_cart = float(hand_to_cart)
        self._c = config
        self._m_c = float(cart_mass)
        self._floor = floor if floor is not None and floor.patches else None
        th = math.radians(config.slope_deg)
        g = config.gravity
        self._g_cos = g * math.cos(th)
        self._mu_g = config.friction_coefficient * g * math.cos(th) + g * math.sin(th)
        self.force_estimate_input = self.DeclareVectorInputPort("force_estimate", 2)
        self.com_plan_input = self.DeclareVectorInputPort("com_plan", 6)
        self.compensating_input = self.DeclareVectorInputPort("compensating", 1)
        self.sample_weight_input = self.DeclareVectorInputPort("sample_weight", 1)
        self.plan_input = declare_plan_input(self)
        self.hand_position_input = self.DeclareVectorInputPort("hand_position", 2)
        # the running step's weighted sums of F and ẍ, flagged "disturbed" by a
        # tick of compensation (see WholeStepMeans)
        self._means = WholeStepMeans(config.skip_steps, config.min_step_weight)
        self._acc_index = self.DeclareDiscreteState(self._means.initial())
        self._seg_index = self.DeclareDiscreteState(np.zeros(SEGMENT_SIZE))
        b0 = baseline[0] if baseline is not None else np.nan
        self._ref_index = self.DeclareDiscreteState(
            np.array([b0, 0.0 if baseline is None else 1.0, 0.0, 0.0, 0.0, 0.0]))
        self._out_index = self.DeclareDiscreteState(np.array([0.0, 0.0, 0.0, np.nan]))
        # with a floor map and the hands measured: the running step's
        # [index, Σ mu, ticks, min mu, max mu, the last step was at an edge]
        # (min and max within the margin)
        self._floor_index = self.DeclareDiscreteState(
            np.array([-1.0, 0.0, 0.0, np.inf, -np.inf, 0.0]))
        ticket = {self.discrete_state_ticket(self._out_index)}
        points = config.mass_calibration
        for name, k in (("mass_estimate", _MASS), ("estimate_count", _COUNT),
                        ("change_count", _CHANGES), ("change_time", _CHANGE_TIME)):
            if k == _MASS and points:  # the robot's own calibration (the config doc)
                def calc(ctx, out):
                    out.SetFromVector([calibrated_mass(float(self._out(ctx)[_MASS]), points)])
            else:
                def calc(ctx, out, k=k):
                    out.SetFromVector([self._out(ctx)[k]])
            port = self.DeclareVectorOutputPort(name, 1, calc, prerequisites_of_calc=ticket)
            setattr(self, f"{name}_output", port)
        self.baseline_known_output = self.DeclareVectorOutputPort(
            "baseline_known", 1,
            lambda ctx, out: out.SetFromVector(
                [ctx.get_discrete_state(self._ref_index).get_value()[_KNOWN]]),
            prerequisites_of_calc={self.discrete_state_ticket(self._ref_index)})
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=period, offset_sec=0.0, update=self._Update)

    def _out(self, context) -> np.ndarray:
        return context.get_discrete_state(self._out_index).get_value()

    def _load(self, push: float, acc: float, ref, floor_delta: float = 0.0) -> float:
        """Eq. (3) for a step of mean push ``push`` (less the cart's own
        inertia and its own drag's change on the floor map) and planned
        acceleration ``acc`` [kg]; ``floor_delta`` = g cos θ (mu_k − mu)
        [m/s²]."""
        return (push - ref[_B]) / (self._mu_g + floor_delta + acc)

    def floor_delta(self, plan, index: int) -> float:
        """``g cos θ (mu_k − mu)`` [m/s²] of step ``index`` of ``plan``: mu_k
        the floor map's mean under the plan's own cart pose over the step (16
        samples; a run uses the cart placed by the measured hands, the class
        doc);
        0 without a map."""
        if self._floor is None:
            return 0.0
        b = plan.step_boundaries()
        if not 0 <= index < len(b) - 1:
            return 0.0
        ratio = float(np.mean(self._floor.ratios(plan, np.linspace(b[index], b[index + 1], 16))))
        return self._g_cos * self._floor.mu * (ratio - 1.0)

    def cart_pose(self, hands_xy, psi: float) -> tuple[float, float, float]:
        """The cart frame's (x, y, yaw) [m, m, rad]: ``hand_to_cart`` ahead of
        the hands' midpoint ``hands_xy`` [m] along the heading ``psi`` [rad]."""
        d = self._hand_to_cart
        return (float(hands_xy[0]) + d * math.cos(psi),
                float(hands_xy[1]) + d * math.sin(psi), psi)

    def _floor_tick(self, fl, t, steps, pauses, plan, context):
        """One tick of the floor map's per-step mean (``fl`` in place): the
        believed coefficient under the cart placed by the measured hands.
        Returns ``(index, mean mu, edge)`` of the step this tick finished (edge:
        the coefficient changed within the step or the one before, the cart
        taken anywhere within :data:`EDGE_MARGIN_M` along its heading), or
        None."""
        k = WholeStepMeans.tick_step(t, steps, pauses)
        finished = None
        if k != int(fl[0]):
            edge = bool(fl[2] > 0 and fl[4] - fl[3] > 1e-9)
            if fl[0] >= 0 and fl[2] > 0:
                finished = (int(fl[0]), fl[1] / fl[2], edge or fl[5] > 0.5)
            fl[:] = [k, 0.0, 0.0, np.inf, -np.inf, float(edge)]
        if 0 <= k < len(steps) - 1:
            x, y, psi = self.cart_pose(self.hand_position_input.Eval(context), plan.heading(t))
            mu = self._floor.at(x, y, psi)
            fl[1] += mu
            fl[2] += 1.0
            c, s = EDGE_MARGIN_M * math.cos(psi), EDGE_MARGIN_M * math.sin(psi)
            lo, hi = (self._floor.at(x - c, y - s, psi), self._floor.at(x + c, y + s, psi))
            fl[3] = min(fl[3], mu, lo, hi)
            fl[4] = max(fl[4], mu, lo, hi)
        return finished

    def _segment_df(self, seg) -> float:
        """The degrees of freedom of the segment's scatter: its steps less
        one, or with ``change_per_side`` less the number of sides it has."""
        n = seg[_N]
        if not self._c.change_per_side:
            return max(n - 1, 0)
        return max(n - float(seg[_N_ODD] > 0) - float(n - seg[_N_ODD] > 0), 0)

    def _segment_ss(self, seg, known: bool) -> float:
        """The segment's sum of squared deviations from its mean (with
        ``change_per_side``: from each side's mean), in N²."""
        n = seg[_N]
        if n < 2:
            return 0.0
        if self._c.change_per_side:
            n_odd, s_odd = seg[_N_ODD], seg[_SUM_ODD]
            n_even, s_even = n - n_odd, seg[_SUM_X] - s_odd
            ss = seg[_SUM_X2] - (s_odd * s_odd / n_odd if n_odd else 0.0) \
                - (s_even * s_even / n_even if n_even else 0.0)
            ss = max(0.0, ss)
        else:
            mean = seg[_SUM_X] / n
            ss = max(0.0, seg[_SUM_X2] - n * mean * mean)
        return ss * self._mu_g**2 if known else ss

    def _scatter_sigma(self, seg, ref, known: bool) -> float:
        """The standard deviation of the whole steps about their levels,
        pooled over the finished segments and the current one (the walk's
        noise does not change with the load), or the current segment's alone
        from 3 steps on when that is larger, in the unit of x; 0 with fewer
        than 2 degrees of freedom."""
        df = ref[_POOL_DF] + self._segment_df(seg)
        if df < 2:
            return 0.0
        ss = self._segment_ss(seg, known)
        sigma_n = math.sqrt((ref[_POOL_SS] + ss) / df)
        df_seg = self._segment_df(seg)
        if seg[_N] >= 3 and df_seg > 0:  # a heavier load can make the walk noisier
            sigma_n = max(sigma_n, math.sqrt(ss / df_seg))
        return sigma_n / self._mu_g if known else sigma_n

    def _scatter_threshold(self, seg, ref, known: bool) -> float:
        """``change_sigma_factor`` times :meth:`_scatter_sigma` (0 with the
        factor 0)."""
        k = self._c.change_sigma_factor
        return k * self._scatter_sigma(seg, ref, known) if k > 0.0 else 0.0

    def _pair_level(self, seg, odd: bool, side: float) -> float | None:
        """The level of side ``odd`` without the pending step (None: it is
        the only step of that side)."""
        p_odd = seg[_PEND_SIDE] > 1.5
        if p_odd != odd:
            return self._level(seg, odd, side)
        n_side = seg[_N_ODD] if odd else seg[_N] - seg[_N_ODD]
        s_side = seg[_SUM_ODD] if odd else seg[_SUM_X] - seg[_SUM_ODD]
        if n_side < 2:
            return None
        return (s_side - seg[_PEND_X]) / (n_side - 1)

    def _pool(self, seg, ref, known: bool) -> None:
        """Adds the ending segment's scatter to the pool."""
        if seg[_N] >= 2:
            ref[_POOL_SS] += self._segment_ss(seg, known)
            ref[_POOL_DF] += self._segment_df(seg)

    @staticmethod
    def _start(seg, x: float, tentative: float, sign: float, odd: bool) -> None:
        """A new segment of one step ``x``."""
        seg[:] = 0.0
        seg[:9] = [1, x, x, tentative, sign, 0.0, x * x, float(odd), x if odd else 0.0]

    @staticmethod
    def _join(seg, x: float, odd: bool) -> None:
        """Adds one step ``x`` of side ``odd`` to the segment's sums."""
        seg[_N] += 1
        seg[_SUM_X] += x
        seg[_SUM_X2] += x * x
        seg[_N_ODD] += float(odd)
        seg[_SUM_ODD] += x if odd else 0.0

    @staticmethod
    def _remove(seg, ref, x: float, odd: bool) -> None:
        """Takes one step ``x`` of side ``odd`` out of the segment's sums (the
        side offset is forgotten unless both sides remain)."""
        seg[_N] -= 1
        seg[_SUM_X] -= x
        seg[_SUM_X2] -= x * x
        if odd:
            seg[_N_ODD] -= 1
            seg[_SUM_ODD] -= x
        if seg[_N_ODD] == 0 or seg[_N_ODD] == seg[_N]:
            ref[_SIDE], ref[_SIDE_KNOWN] = 0.0, 0.0

    def _drop_untested(self, seg, ref) -> None:
        """Takes the segment's latest step out of it when it joined untested."""
        if seg[_UNTESTED_LAST] and seg[_N] >= 2:
            for side_k in (_PROV_SIDE, _PROV2_SIDE):
                if seg[side_k] and seg[_UNTESTED_LAST] == seg[side_k]:
                    seg[side_k] = 0.0  # the same step
            self._remove(seg, ref, seg[_UNTESTED_X], seg[_UNTESTED_LAST] > 1.5)
            seg[_UNTESTED_LAST] = 0.0

    def _level(self, seg, odd: bool | None = None, side: float = 0.0) -> float:
        """The segment's level: the mean of its steps of the parity ``odd``
        when it has some, else the other side's mean shifted by ``side`` (the
        odd-minus-even offset, in the unit of x); None: the mean of both
        parities' means (balanced over left and right steps) when it has
        both, else of all its steps."""
        n, n_odd = seg[_N], seg[_N_ODD]
        s_odd, s_even, n_even = seg[_SUM_ODD], seg[_SUM_X] - seg[_SUM_ODD], n - n_odd
        if odd is None:
            if n_odd > 0 and n_even > 0:
                return 0.5 * (s_odd / n_odd + s_even / n_even)
            return seg[_SUM_X] / n
        if odd:
            return s_odd / n_odd if n_odd > 0 else s_even / n_even + side
        return s_even / n_even if n_even > 0 else s_odd / n_odd - side

    def _side(self, seg, ref, known: bool) -> None:
        """Keeps the segment's odd-minus-even offset [N] once it has both."""
        n_odd, n_even = seg[_N_ODD], seg[_N] - seg[_N_ODD]
        if n_odd > 0 and n_even > 0:
            d = seg[_SUM_ODD] / n_odd - (seg[_SUM_X] - seg[_SUM_ODD]) / n_even
            ref[_SIDE], ref[_SIDE_KNOWN] = (d * self._mu_g if known else d), 1.0

    def close_step(self, f: float, a: float, t: float, seg, ref, out,
                   disturbed: bool = False, step: int = 0, odd: bool | None = None,
                   floor_delta: float = 0.0) -> None:
        """Classifies one finished whole step of mean push ``f`` [N] and mean
        planned acceleration ``a`` [m/s²] at time ``t`` [s] (``disturbed``: the
        compensation was blending in during it); updates the segment,
        reference and output state vectors in place (see the class doc);
        ``step`` is the step's index in the plan; ``odd`` its side, True for a
        right swing (None: the index's parity, the straight walk's sides, left
        first). Left and right steps are compared with the level of their own
        side: after a stop a bout starts with a left swing again, so the
        parity of the index alone may name the wrong side. ``floor_delta``
        (:meth:`floor_delta`) takes a floor patch's change of the drag out."""
        odd = bool(step % 2) if odd is None else bool(odd)
        push = f - self._m_c * a - self._m_c * floor_delta
        known = bool(ref[_KNOWN])
        x = self._load(push, a, ref, floor_delta) if known else push
        h = self._c.change_threshold_kg * (1.0 if known else self._mu_g)
        publish = False
        continuation = (seg[_N] > 0 and seg[_TENTATIVE]
                        and seg[_SIGN] * (x - seg[_FIRST_X]) > 0.5 * h)
        seg[_AGE] += 1
        if disturbed and not (continuation and seg[_AGE] == 1):
            return
        confirm = self._c.publish_confirmed
        if seg[_N] == 0:
            publish = known and not confirm
            changed = known and abs(x) > h  # calibrated, and the cart is loaded
            self._start(seg, x, float(changed), math.copysign(1.0, x) if changed else 0.0, odd)
            if self._c.first_step_provisional and step == self._c.skip_steps:
                seg[_PROV_X], seg[_PROV_SIDE] = x, 2.0 if odd else 1.0
            if changed:
                out[_CHANGES] += 1
                out[_CHANGE_TIME] = t
        else:
            side = ref[_SIDE] / self._mu_g if known else ref[_SIDE]
            level = self._level(seg, odd, side)
            side_code = 2.0 if odd else 1.0
            n_side = seg[_N_ODD] if odd else seg[_N] - seg[_N_ODD]
            # a side whose only step is a provisional blend step has no level yet
            blend_only = bool(seg[_BLEND_SIDE] == side_code and n_side == 1)
            untested = blend_only or (self._c.change_per_side and not ref[_SIDE_KNOWN]
                                      and n_side == 0)
            sigma = self._scatter_sigma(seg, ref, known)
            k = self._c.change_sigma_factor
            single = max(h, k * sigma) if k > 0.0 else h
            kp = self._c.change_pair_sigma_factor
            pair_level = (self._pair_level(seg, odd, side)
                          if kp > 0.0 and seg[_PEND_SIDE] and not untested and seg[_N] >= 2
                          else None)
            pair = (pair_level is not None and not continuation
                    and abs(x - level) <= single
                    and seg[_PEND_DEV] * (x - pair_level) > 0
                    and abs(x - pair_level) > max(h, kp * seg[_PEND_SIGMA]))
            if pair:
                # this step and the pending one before it both lie beyond the
                # pair threshold on the same side: a change at the pending step
                sign = math.copysign(1.0, x - pair_level)
                p_x, p_odd = seg[_PEND_X], seg[_PEND_SIDE] > 1.5
                p_push, p_acc, p_fd = seg[_PEND_PUSH], seg[_PEND_ACC], seg[_PEND_FD]
                self._remove(seg, ref, p_x, p_odd)
                if not known and sign < 0:
                    self._start(seg, x, 0.0, 0.0, odd)  # as for a single step below
                    ref[_SIDE], ref[_SIDE_KNOWN] = 0.0, 0.0
                    return
                self._pool(seg, ref, known)
                if not known:
                    ref[_B], ref[_KNOWN] = self._level(seg), 1.0
                    p_x = self._load(p_push, p_acc, ref, p_fd)
                    x = self._load(push, a, ref, floor_delta)
                self._start(seg, p_x, 1.0, sign, p_odd)
                if sign * (x - p_x) > 0.5 * self._c.change_threshold_kg:
                    self._start(seg, x, 1.0, sign, odd)  # the pending step held it in part
                else:
                    self._join(seg, x, odd)
                    self._side(seg, ref, True)
                    seg[_TENTATIVE] = 0.0
                ref[_SIDE_KNOWN] = 0.0  # the new level's side offset is learnt anew
                out[_CHANGES] += 1
                out[_CHANGE_TIME] = t
                publish = True
            elif continuation:
                # the first step held part of it; a continuation on a disturbed
                # step is the last one (the compensation's own transient must
                # not read as more of the change, step after step)
                self._start(seg, x, 1.0, seg[_SIGN], odd)
                if disturbed and self._c.blend_step_provisional:
                    seg[_BLEND_X], seg[_BLEND_SIDE] = x, side_code
                ref[_SIDE_KNOWN] = 0.0  # the new level's side offset is learnt anew
                publish = True
            elif not untested and abs(x - level) > single:
                sign = math.copysign(1.0, x - level)
                if not known and sign < 0:
                    # below the level taken for the empty cart: those steps were
                    # the start-up (or a load already on); the level restarts
                    self._start(seg, x, 0.0, 0.0, odd)
                    ref[_SIDE], ref[_SIDE_KNOWN] = 0.0, 0.0
                    return
                self._drop_untested(seg, ref)
                self._pool(seg, ref, known)
                if not known:  # the level before the first change: the empty cart
                    ref[_B], ref[_KNOWN] = self._level(seg), 1.0
                    x = self._load(push, a, ref, floor_delta)
                self._start(seg, x, 1.0, sign, odd)
                ref[_SIDE_KNOWN] = 0.0  # the new level's side offset is learnt anew
                out[_CHANGES] += 1
                out[_CHANGE_TIME] = t
                publish = not confirm
            else:
                self._join(seg, x, odd)
                # 1: an untested even step, 2: an untested odd step; 0: tested
                seg[_UNTESTED_X], seg[_UNTESTED_LAST] = x, (2.0 if odd else 1.0) * untested
                if seg[_BLEND_SIDE] == side_code:
                    # a whole step of its side replaces the blend step
                    self._remove(seg, ref, seg[_BLEND_X], odd)
                    seg[_BLEND_SIDE] = 0.0
                if (self._c.first_step_provisional and self._c.provisional_steps > 1
                        and step == self._c.skip_steps + 1 and seg[_PROV2_SIDE] == 0.0
                        and seg[_PROV_SIDE] != side_code):
                    seg[_PROV2_X], seg[_PROV2_SIDE] = x, side_code
                for x_k, side_k in ((_PROV_X, _PROV_SIDE), (_PROV2_X, _PROV2_SIDE)):
                    if seg[side_k] == side_code and not untested:
                        # a tested step of its side replaces a provisional first step
                        self._remove(seg, ref, seg[x_k], odd)
                        seg[side_k] = 0.0
                # the pair test's pending step: a tested step beyond its threshold
                seg[_PEND_SIDE] = 0.0
                if kp > 0.0 and not untested and abs(x - level) > max(h, kp * sigma):
                    seg[_PEND_SIDE], seg[_PEND_X], seg[_PEND_DEV] = side_code, x, x - level
                    seg[_PEND_SIGMA], seg[_PEND_PUSH] = sigma, push
                    seg[_PEND_ACC], seg[_PEND_FD] = a, floor_delta
                self._side(seg, ref, known)
                seg[_TENTATIVE] = 0.0
                publish = known and seg[_N] <= self._c.window_steps
        if ref[_KNOWN]:
            m = self._level(seg)
            out[_MASS] = min(max(m, self._c.min_mass_kg), self._c.max_mass_kg)
            if publish:
                out[_COUNT] += 1

    def _Update(self, context, discrete_state):
        t = context.get_time()
        acc = context.get_discrete_state(self._acc_index).get_value().copy()
        seg = context.get_discrete_state(self._seg_index).get_value().copy()
        ref = context.get_discrete_state(self._ref_index).get_value().copy()
        out = self._out(context).copy()
        plan = self.plan_input.Eval(context)  # the live plan's
        steps = plan.step_boundaries()

        def sample():
            psi = plan.heading(t)  # the push and the acceleration along the heading
            f = self.force_estimate_input.Eval(context)
            x = self.com_plan_input.Eval(context)
            return (sample_weight(self.sample_weight_input, context),
                    along_heading(float(f[0]), float(f[1]), psi),
                    along_heading(float(x[2]), float(x[5]), psi),
                    self.compensating_input.Eval(context)[0] > 0.5)

        pauses = plan_pauses(plan, self._c.max_step_turn, self._c.turn_settle_steps)
        floor_means = None
        if self._floor is not None and self.hand_position_input.HasValue(context):
            fl = context.get_discrete_state(self._floor_index).get_value().copy()
            floor_means = self._floor_tick(fl, t, steps, pauses, plan, context)
            discrete_state.set_value(self._floor_index, fl)
        step = self._means.update(acc, t, steps, sample, pauses)
        if step is not None:  # a whole step of the walk finished
            edge = False
            if floor_means is not None and floor_means[0] == step.index:
                delta = self._g_cos * (floor_means[1] - self._floor.mu)
                edge = floor_means[2]
            else:
                delta = self.floor_delta(plan, step.index)
            self.close_step(step.mean_f, step.mean_a, t, seg, ref, out,
                            disturbed=step.flagged or edge, step=step.index,
                            odd=step_is_right(plan, step.index), floor_delta=delta)
        discrete_state.set_value(self._acc_index, acc)
        discrete_state.set_value(self._seg_index, seg)
        discrete_state.set_value(self._ref_index, ref)
        discrete_state.set_value(self._out_index, out)
