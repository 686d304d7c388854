"""FsrFaultDetector: finds an implausible FSR, drops it and reconstructs its force;
completes a saturated one.

Sits on the estimation side between the FSR readings (after the in-air tare)
and their consumers (``KinematicCom``'s ``fsr_forces``, the ZMP of the
observer, the FSR total, the walking controller's foot forces). Every
``period`` (the NAO's 10 ms; the sample read at a tick is the FSRs' reading of
the previous tick, so the plan is evaluated at ``t − period``) it checks each
FSR against the others, the planned support phase (the swings of the live
:class:`~cartpush_drake.gait.FootstepPlan` on the ``plan`` input, with
``phase_margin`` of each swing left out at lift-off and touch-down, like the
tare; a cache entry of the plan, recomputed when the plan changes) and the planned
body weight ``W = robot_mass · g`` (the normal load ``m g cos θ`` on an
incline). The faults it is to find are injected by the sensor systems from
the scenario's ``sensors.faults``
(:class:`~cartpush_drake.estimation.SensorFault`):

* **in the air** (its foot in the middle of a planned swing, where every FSR
  of that foot must read 0 after the tare): the mean reading of an FSR over
  the swing's last ``air_ticks`` or more ticks is beyond ``±air_tolerance``
  → excluded (a sensor stuck at a loaded value, a drift, a bias the tare does
  not remove);
* **on the ground** (single or double support): the total of the 8 FSRs
  misses ``W`` by more than ``load_tolerance`` (a deficit: a dead sensor or
  one stuck low; a surplus: stuck high) while exactly one FSR of the feet
  planned on the ground (outside their swings widened by ``phase_margin``
  at both ends) is *flat* — its reading stayed within ``flat_tolerance`` of
  one value for ``flat_ticks`` ticks, where a loaded sensor follows the
  moving CoP and a real one has noise — for ``confirm_ticks`` ticks in a row
  → that FSR is excluded. Several flat FSRs (a dropout of every sensor) are
  not localised and exclude nothing; nor does the balance once an FSR is
  excluded (its force is then reconstructed from the same balance), so a
  second fault is found by the air rule only.

An excluded FSR stays excluded for the rest of the run (as on a robot until
the sensor is checked). Correction (the outputs; direct feedthrough of the
readings and the exclusions in the state, so with nothing excluded every
output *is* its input, bit for bit):

* ``fsr_forces``: an excluded FSR's force is reconstructed from the weight
  balance, ``F_k = clip(W − F_other foot − Σ remaining three, 0, W)`` (0 while
  the remaining three read less than ``min_load``: the foot is unloaded). The
  missing force is put at the missing sensor's site, so the foot's total is
  ``W − F_other`` and its CoP comes from all four sites. This is what the
  weight tells; re-weighting the three remaining sensors instead (their CoP,
  scaled to the foot's share) leaves the CoP biased towards them. With
  excluded FSRs in both feet the weight cannot be shared out: they read 0
  (no reconstruction).
* ``zmp``: the CoP of the corrected readings at the FSR sites of the
  ``fsr_sites`` input (the sites of ``nao.FSR_POSITIONS`` placed by
  :class:`~cartpush_drake.systems.fsr_zmp.FsrZmp` in the frame of its ZMP,
  the world of the robot's belief: encoders, IMU attitude and the planned
  support foot, no pose of the simulated robot); the input ZMP while nothing
  is excluded (or the corrected total is below ``min_load``);
* ``foot_forces``: each foot's corrected sum (the input while nothing is
  excluded). Both are built from the corrected tared readings, not as the
  input plus a correction: the tare keeps learning a faulty sensor's in-air
  reading, so its tared and untared readings part (a stuck one by up to its
  stuck value);
* ``faults``: 1 for each excluded FSR (``nao.FSR_NAMES`` order), else 0.

**Saturation.** A NAO FSR reads 0–25 N (``nao.FSR_RANGE``); a single-support
foot carries about 52 N on four sensors, so when its CoP is near the toes or
the heel a pair of sensors reaches the top of the range and the rest of
their force is not read: the foot's CoP is pulled towards its middle, and a
push that moves the CoP changes the reading less than it should. A reading
on the ``fsr_raw`` input (the untared readings) within ``saturation_margin``
of ``full_scale`` is *saturated*. A saturated reading is flat, so it is never
excluded by the flatness rule. With ``complete_saturated`` each tick the
deficit of the weight balance, ``clip(W − Σ corrected readings, 0, W)``, is shared equally among
the saturated FSRs that are not excluded and added to their readings (the
balance tells how much is missing, not where: the two front or the two rear
sensors of a foot share one x, so the sagittal CoP is exact when one pair
saturates). The CoP ``zmp`` is then the input's, with the added forces put at
their sites (the weight balance of the input's readings and of the added
forces); ``fsr_forces`` and ``foot_forces`` carry the additions. With
nothing completed and nothing excluded every output is its input, bit for
bit; with ``fsr_raw`` unconnected no reading is saturated. ``saturated`` outputs the
flags.

The readings are expected tared (a constant bias above ``air_tolerance`` is
otherwise excluded as a fault).
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from cartpush_drake.dynamics import GRAVITY
from cartpush_drake.gait import declare_plan_input
from cartpush_drake.robots import nao as nao_model

N_FSR = 8  # 4 per foot, left first (``nao.FSR_NAMES``)


@dc.dataclass
class FsrFaultDetectorConfig:
    """Thresholds of the FSR fault detector (the healthy walk's readings they
    are set against are in ``benchmarks/RESULTS.md``, "Sensor faults").

    Args:
        period: update period [s] (the NAO's 10 ms).
        robot_mass: the robot's mass of the weight balance W = m g [kg].
        gravity: g [m/s²].
        phase_margin: fraction of each planned swing left out at both ends
            (lift-off, touch-down) by both rules [-].
        load_tolerance: on the ground: ``|W − FSR total|`` beyond which a flat
            FSR of a planned-loaded foot is excluded [N].
        flat_tolerance: a reading within this of one value is flat [N].
        flat_ticks: ticks a reading must stay flat [-].
        confirm_ticks: consecutive ticks the on-the-ground rule must hold [-].
        air_tolerance: mid swing: ``|mean reading|`` beyond which an FSR is
            excluded [N].
        air_ticks: mid-swing ticks that mean needs at least [-].
        min_load: the remaining FSRs of a foot with an excluded one read
            less than this: the foot is unloaded, nothing reconstructed [N].
    """

    period: float = 0.01  # [s]
    robot_mass: float = 5.305  # [kg]
    gravity: float = GRAVITY  # [m/s²]
    phase_margin: float = 0.2  # [-]
    load_tolerance: float = 6.0  # [N]
    flat_tolerance: float = 0.01  # [N]
    flat_ticks: int = 20  # [ticks]
    confirm_ticks: int = 5  # [ticks]
    air_tolerance: float = 2.0  # [N]
    air_ticks: int = 10  # [ticks]
    min_load: float = 2.0  # [N]
    full_scale: float = nao_model.FSR_RANGE  # [N]
    saturation_margin: float = 0.05  # [N]
    complete_saturated: bool = False

    def validate(self) -> None:
        if not (self.period > 0 and self.robot_mass > 0 and self.gravity > 0):
            raise ValueError("fault detector: period, robot_mass, gravity > 0 needed")
        if not 0.0 <= self.phase_margin < 0.5:
            raise ValueError("fault detector: phase_margin must be in [0, 0.5)")
        if min(self.load_tolerance, self.flat_tolerance, self.air_tolerance,
               self.min_load, self.saturation_margin) < 0:
            raise ValueError("fault detector: tolerances and min_load >= 0 needed")
        if not self.full_scale > self.saturation_margin:
            raise ValueError("fault detector: full_scale must be > saturation_margin")
        if min(self.flat_ticks, self.confirm_ticks, self.air_ticks) < 1:
            raise ValueError("fault detector: flat_ticks, confirm_ticks, air_ticks >= 1")


class FsrFaultDetector(LeafSystem):
    """Excludes implausible FSRs and corrects the readings (see the module doc).

    .. pydrake_system::

        name: FsrFaultDetector
        input_ports:
        - fsr_forces
        - zmp
        - foot_forces
        - fsr_sites
        - plan
        - fsr_raw
        output_ports:
        - fsr_forces
        - zmp
        - foot_forces
        - faults
        - saturated

    Ports:
        fsr_forces (in): the 8 tared readings [N] (``FsrTare``, or the FSRs).
        zmp (in): the FSR ZMP (x, y) [m] (``FsrZmp.zmp``).
        foot_forces (in): the feet's summed readings [N] (``FsrZmp``).
        fsr_sites (in): the 8 FSR sites (x, y) in the frame of the ``zmp``
            input, ``[x_0, y_0, …, x_7, y_7]`` [m] (``FsrZmp.fsr_sites``; read
            only while an FSR is excluded).
        plan (in): the footstep plan (``FootstepPlanner.plan``): the
            planned swings.
        fsr_raw (in): the 8 untared readings [N] (the FSRs; optional:
            unconnected, nothing is saturated).
        fsr_forces, zmp, foot_forces (out): corrected (module doc).
        faults: 1 per excluded FSR [-].
        saturated: 1 per FSR whose ``fsr_raw`` reading is saturated [-].

    Args:
        config: the thresholds.
    """

    def __init__(self, config: FsrFaultDetectorConfig | None = None):
        super().__init__()
        self._config = config = config or FsrFaultDetectorConfig()
        config.validate()
        self._weight = float(config.robot_mass * config.gravity)
        self.fsr_forces_input = self.DeclareVectorInputPort("fsr_forces", N_FSR)
        self.zmp_input = self.DeclareVectorInputPort("zmp", 2)
        self.foot_forces_input = self.DeclareVectorInputPort("foot_forces", 2)
        self.fsr_sites_input = self.DeclareVectorInputPort("fsr_sites", 2 * N_FSR)
        self.plan_input = declare_plan_input(self)
        self.fsr_raw_input = self.DeclareVectorInputPort("fsr_raw", N_FSR)
        # the plan's mid swings and its swings widened by the margin, per foot
        self._phases = self.DeclareCacheEntry(
            description="the plan's mid swings and widened swings",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(({}, {})),
                calc=lambda ctx, value: value.set_value(
                    self.phases(self.plan_input.Eval(ctx)))),
            prerequisites_of_calc={self.plan_input.ticket()})
        self._excluded_index = self.DeclareDiscreteState(N_FSR)
        # flatness: each reading's anchor value and the ticks it stayed there
        self._anchor_index = self.DeclareDiscreteState(N_FSR)
        self._flat_index = self.DeclareDiscreteState(N_FSR)
        # mid swing: the sum and number of readings of the current swing
        self._air_sum_index = self.DeclareDiscreteState(N_FSR)
        self._air_count_index = self.DeclareDiscreteState(N_FSR)
        # on the ground: the consecutive ticks the balance rule held
        self._confirm_index = self.DeclareDiscreteState(N_FSR)
        self.fsr_forces_output = self.DeclareVectorOutputPort(
            "fsr_forces", BasicVector(N_FSR), self._CalcForces)
        self.zmp_output = self.DeclareVectorOutputPort("zmp", BasicVector(2), self._CalcZmp)
        self.foot_forces_output = self.DeclareVectorOutputPort(
            "foot_forces", BasicVector(2), self._CalcFootForces)
        self.faults_output = self.DeclareStateOutputPort("faults", self._excluded_index)
        self.saturated_output = self.DeclareVectorOutputPort(
            "saturated", BasicVector(N_FSR),
            lambda ctx, out: out.SetFromVector(self.saturated(ctx).astype(float)))
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=config.period, offset_sec=0.0, update=self._Update)

    @property
    def weight(self) -> float:
        """The planned body weight W of the balance [N]."""
        return self._weight

    def phases(self, plan) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """The ``plan``'s swings per foot ("L", "R": (k, 2) [s]) shortened by
        ``phase_margin`` of their duration at both ends (mid swing), and
        widened by it (planned in the air or near it)."""
        m = self._config.phase_margin
        return ({side: plan.swing_intervals(side, m) for side in "LR"},
                {side: plan.swing_intervals(side, -m) for side in "LR"})

    def in_mid_swing(self, context, t: float) -> tuple[bool, bool]:
        """(left, right) in the middle of a swing at ``t`` [s] of the plan on
        the ``plan`` input in ``context``."""
        swings = self._phases.Eval(context)[0]
        return tuple(bool(np.any((iv[:, 0] <= t) & (t <= iv[:, 1])))
                     for iv in (swings["L"], swings["R"]))

    def planned_loaded(self, context, t: float) -> tuple[bool, bool]:
        """(left, right) planned on the ground at ``t`` [s] by the plan on the
        ``plan`` input in ``context``: outside its swings widened by the
        margin at both ends (lift-off and touch-down left out)."""
        bands = self._phases.Eval(context)[1]
        return tuple(not bool(np.any((iv[:, 0] <= t) & (t <= iv[:, 1])))
                     for iv in (bands["L"], bands["R"]))

    # -- correction (outputs) ---------------------------------------------------

    def corrected(self, forces, excluded) -> np.ndarray:
        """The readings [N] with the ``excluded`` FSRs (8 flags) reconstructed
        from the weight balance (module doc)."""
        f = np.array(forces, dtype=float)
        ex = np.asarray(excluded, dtype=float) > 0.5
        if not ex.any():
            return f
        out = f.copy()
        out[ex] = 0.0
        feet = [bool(ex[0:4].any()), bool(ex[4:8].any())]
        if feet[0] != feet[1]:
            j = 0 if feet[0] else 1
            mine, other = slice(4 * j, 4 * j + 4), slice(4 - 4 * j, 8 - 4 * j)
            rest = float(out[mine].sum())
            if rest >= self._config.min_load:
                missing = min(max(self._weight - float(f[other].sum()) - rest, 0.0),
                              self._weight)
                k = np.nonzero(ex[mine])[0] + mine.start
                out[k] = missing / len(k)
        return out

    def saturated(self, context) -> np.ndarray:
        """The 8 flags (bool) of the readings on ``fsr_raw`` within
        ``saturation_margin`` of ``full_scale`` (none while it is unconnected)."""
        if not self.fsr_raw_input.HasValue(context):
            return np.zeros(N_FSR, dtype=bool)
        raw = np.asarray(self.fsr_raw_input.Eval(context), dtype=float)
        return raw >= self._config.full_scale - self._config.saturation_margin

    def added(self, forces, saturated) -> np.ndarray:
        """The force [N] added to each of the 8 readings: to the ``saturated``
        ones (8 flags) the weight balance's deficit ``W − Σ forces`` of the
        (corrected) readings ``forces`` [N], clipped to [0, W], shared
        equally; 0 to the others."""
        add = np.zeros(N_FSR)
        if saturated.any():
            missing = min(max(self._weight - float(np.sum(forces)), 0.0), self._weight)
            add[saturated] = missing / int(saturated.sum())
        return add

    def _inputs(self, context):
        f = np.asarray(self.fsr_forces_input.Eval(context), dtype=float)
        ex = context.get_discrete_state(self._excluded_index).get_value()
        return f, ex

    def _corrected_and_added(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The readings with the excluded FSRs reconstructed, the exclusion
        flags and the forces added to the saturated readings [N]."""
        f, ex = self._inputs(context)
        g = self.corrected(f, ex)
        if not self._config.complete_saturated:
            return g, ex, np.zeros(N_FSR)
        sat = self.saturated(context) & ~(ex > 0.5)
        return g, ex, self.added(g, sat)

    def _CalcForces(self, context, output):
        g, _, add = self._corrected_and_added(context)
        output.SetFromVector(g + add)

    def _CalcFootForces(self, context, output):
        g, ex, add = self._corrected_and_added(context)
        if ex.any():
            g = g + add
            output.SetFromVector([g[0:4].sum(), g[4:8].sum()])
        else:
            output.SetFromVector(np.asarray(self.foot_forces_input.Eval(context))
                                 + [add[0:4].sum(), add[4:8].sum()])

    def _CalcZmp(self, context, output):
        g, ex, add = self._corrected_and_added(context)
        if not ex.any():
            zmp = np.asarray(self.zmp_input.Eval(context), dtype=float)
            if add.any():
                total = float(np.sum(self.foot_forces_input.Eval(context)))
                sites = np.asarray(self.fsr_sites_input.Eval(context)).reshape(N_FSR, 2)
                zmp = (zmp * total + add @ sites) / (total + add.sum())
            output.SetFromVector(zmp)
            return
        g = g + add
        if g.sum() < self._config.min_load:
            output.SetFromVector(self.zmp_input.Eval(context))
            return
        sites = np.asarray(self.fsr_sites_input.Eval(context)).reshape(N_FSR, 2)
        output.SetFromVector((g @ sites) / g.sum())

    # -- detection (periodic update) --------------------------------------------

    def _Update(self, context, discrete_state):
        cfg = self._config
        state = context.get_discrete_state
        f = np.asarray(self.fsr_forces_input.Eval(context), dtype=float)
        ex = state(self._excluded_index).get_value() > 0.5
        # flatness
        anchor = state(self._anchor_index).get_value().copy()
        flat_count = state(self._flat_index).get_value().copy()
        same = np.abs(f - anchor) <= cfg.flat_tolerance
        flat_count = np.where(same, flat_count + 1.0, 0.0)
        anchor = np.where(same, anchor, f)
        flat = flat_count >= cfg.flat_ticks
        # in the air: the mean of the current mid swing
        air = self.in_mid_swing(context, context.get_time() - cfg.period)
        air_sum = state(self._air_sum_index).get_value().copy()
        air_count = state(self._air_count_index).get_value().copy()
        for j in (0, 1):
            sl = slice(4 * j, 4 * j + 4)
            if air[j]:
                air_sum[sl] += f[sl]
                air_count[sl] += 1.0
            else:
                air_sum[sl] = 0.0
                air_count[sl] = 0.0
        air_fault = (air_count >= cfg.air_ticks) & (
            np.abs(air_sum / np.maximum(air_count, 1.0)) > cfg.air_tolerance)
        # on the ground: the weight balance and exactly one flat FSR of the
        # planned-loaded feet (one balance localises one FSR: not once one is out)
        load_fault = np.zeros(N_FSR, dtype=bool)
        if not ex.any():
            loaded = self.planned_loaded(context, context.get_time() - cfg.period)
            sat = self.saturated(context)
            candidates = [k for k in np.nonzero(flat & ~sat)[0] if loaded[k // 4]]
            if abs(self._weight - f.sum()) > cfg.load_tolerance and len(candidates) == 1:
                load_fault[candidates[0]] = True
        confirm = state(self._confirm_index).get_value()
        confirm = np.where(load_fault & ~ex, confirm + 1.0, 0.0)
        ex = ex | air_fault | (confirm >= cfg.confirm_ticks)
        discrete_state.set_value(self._excluded_index, ex.astype(float))
        discrete_state.set_value(self._anchor_index, anchor)
        discrete_state.set_value(self._flat_index, flat_count)
        discrete_state.set_value(self._air_sum_index, air_sum)
        discrete_state.set_value(self._air_count_index, air_count)
        discrete_state.set_value(self._confirm_index, confirm)
