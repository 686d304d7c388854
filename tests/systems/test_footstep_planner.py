"""FootstepPlanner, the live footstep plan: the straight walk exactly as
``FootstepPlan(walk, duration)``, a step-length change that keeps every lifted
footstep and re-plans the rest (footsteps, ZMP reference and the preview
window checked against a construction by hand), the plan output computed
only when the plan changes, a closed-loop reduced walk through a change, and
no consumer constructor taking a plan any more (the plan comes from the port
only)."""

from __future__ import annotations

import copy
import inspect
import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, PortDataType
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from cartpush_drake.diagrams import make_diagram
from cartpush_drake.estimation import WholeStepMeans
from cartpush_drake.evaluation.metrics import reduced_fall_time
from cartpush_drake.gait import FootstepPlan, WalkConfig
from cartpush_drake.scenario import load_scenario, parse_scenario
from cartpush_drake.systems.footstep_planner import FootstepPlanner
from cartpush_drake.systems.fsr_fault_detector import FsrFaultDetector
from cartpush_drake.systems.fsr_tare import FsrTare
from cartpush_drake.systems.fsr_zmp import FsrZmp
from cartpush_drake.systems.load_change_estimator import LoadChangeEstimator
from cartpush_drake.systems.mass_estimator import MassEstimator, MassEstimatorConfig
from cartpush_drake.systems.walking_ik import WalkingIK, WalkingIKConfig
from cartpush_drake.systems.zmp_reference import ZmpReference
from cartpush_drake.systems.zmp_trim import ZmpTrim, ZmpTrimConfig

T = 0.01
DURATION = 10.0
#: The default walk: 14 steps, footstep i lifts at 1.65 + 0.75 i s and lands
#: 0.6 s later, left first, 0.04 m ahead of the other foot (the last closes).
WALK = WalkConfig()
N_STEPS = 14
#: The change: 0.07 m commanded before the tick at 3.30 s; footsteps 0–2
#: (lifted at 1.65, 2.4 and 3.15 s) are kept, 3–13 re-planned.
T_CHANGE, NEW_LENGTH = 3.30, 0.07


def _x_straight(i: int) -> float:
    return 0.04 * min(i + 1, N_STEPS - 1)


def _x_changed(i: int) -> float:
    """Footstep i's x after the change, by hand: 0.04, 0.08, 0.12, then
    0.07 further each, the last one beside the one before."""
    if i <= 2:
        return 0.04 * (i + 1)
    return 0.12 + NEW_LENGTH * (min(i, N_STEPS - 2) - 2)


def _zmp_by_hand(t: float, xs) -> tuple[float, float]:
    """The ZMP reference at ``t`` [s] of the walk with footstep x ``xs``
    (offset 0): at (0, 0) until 1.5 s, a 0.15 s ramp onto the right foot,
    then per step i (from 1.65 + 0.75 i s) 0.6 s on the stance foot
    (footstep i − 1), a 0.15 s ramp to footstep i (the last: y = 0)."""
    ys = [0.05 if i % 2 == 0 else -0.05 for i in range(N_STEPS)]
    if t <= 1.5:
        return 0.0, 0.0
    if t <= 1.65:
        return 0.0, -0.05 * (t - 1.5) / 0.15
    i = math.floor((t - 1.65) / 0.75 + 1e-9)
    if i >= N_STEPS:
        return xs[-1], 0.0
    x0, y0 = (0.0, -0.05) if i == 0 else (xs[i - 1], ys[i - 1])
    tau = t - (1.65 + 0.75 * i)
    if tau <= 0.6:
        return x0, y0
    x1, y1 = xs[i], (0.0 if i == N_STEPS - 1 else ys[i])
    f = (tau - 0.6) / 0.15
    return x0 + f * (x1 - x0), y0 + f * (y1 - y0)


class CountingPlanner(FootstepPlanner):
    """A FootstepPlanner that counts the computations of its ``plan`` output."""

    def __init__(self, *args, **kw):
        self.calls = 0
        super().__init__(*args, **kw)

    def _CalcPlan(self, context, output):
        self.calls += 1
        super()._CalcPlan(context, output)


class CountingReference(ZmpReference):
    """A ZmpReference that counts its samplings of the plan's reference."""

    def __init__(self, *args, **kw):
        self.samplings = 0
        super().__init__(*args, **kw)

    def sampled(self, plan):
        self.samplings += 1
        return super().sampled(plan)


def _planner_and_reference(n_preview: int = 150):
    """The planner, a ZmpReference on its plan (offset 0) and a log of the
    window every tick (so the plan is read at every tick)."""
    builder = DiagramBuilder()
    planner = builder.AddSystem(CountingPlanner(WALK, DURATION, period=T))
    ref = builder.AddSystem(CountingReference(T, n_preview, DURATION))
    builder.Connect(planner.plan_output, ref.plan_input)
    zero = builder.AddSystem(ConstantVectorSource([0.0, 0.0]))
    builder.Connect(zero.get_output_port(), ref.zmp_offset_input)
    LogVectorOutput(ref.zmp_ref_window_output, builder, T)
    diagram = builder.Build()
    sim = Simulator(diagram)
    return sim, planner, ref


def _fix_length(sim, planner, value):
    planner.step_length_input.FixValue(
        planner.GetMyMutableContextFromRoot(sim.get_mutable_context()), [value])


def test_the_straight_walk_is_the_gait_plan():
    """Unconnected, with NaN and with the walk's own 0.04 m commanded, the
    plan on the port after 3 s of ticks equals ``FootstepPlan(walk,
    duration)`` footstep by footstep (side, x, y, yaw 0, lift and landing
    times), ZMP knot by knot and boundary by boundary, exactly; its 14
    footsteps are the straight walk's by hand."""
    expected = FootstepPlan(WALK, DURATION)
    for command in (None, math.nan, 0.04):
        sim, planner, _ = _planner_and_reference()
        if command is not None:
            _fix_length(sim, planner, command)
        sim.AdvanceTo(3.0)
        ctx = planner.GetMyContextFromRoot(sim.get_context())
        plan = planner.plan_output.Eval(ctx)
        assert plan is planner.initial_plan
        assert plan.footsteps == expected.footsteps
        for a, b in ((plan._zt, expected._zt), (plan._zx, expected._zx),
                     (plan._zy, expected._zy)):
            np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(plan.step_boundaries(), expected.step_boundaries())
    assert len(expected.footsteps) == N_STEPS
    for i, fs in enumerate(expected.footsteps):
        assert (fs.side, fs.y, fs.yaw) == ("L" if i % 2 == 0 else "R",
                                           0.05 if i % 2 == 0 else -0.05, 0.0)
        assert fs.x == pytest.approx(_x_straight(i), abs=1e-15)
        assert fs.t_lift == pytest.approx(1.65 + 0.75 * i, abs=1e-12)
        assert fs.t_land == pytest.approx(2.25 + 0.75 * i, abs=1e-12)


def test_a_step_length_change_replans_the_unlifted_footsteps():
    """0.07 m commanded before the tick at 3.30 s: the plan is unchanged at
    3.295 s; from the tick at 3.30 s every footstep with t_lift ≤ 3.30 s (the
    three lifted, the third one in the air) is the old one exactly, every
    later one has the old times and y and advances 0.07 m on the footstep
    before (x differences 0.07 m, the last one closing the feet); the step
    boundaries are the old ones. The ZMP reference after the change is the
    construction by hand of the new footsteps to 1e-12 m, while before it
    (until the first re-planned footstep's stance, 4.5 s) it is the old one."""
    sim, planner, _ = _planner_and_reference()
    old = planner.initial_plan
    sim.AdvanceTo(T_CHANGE - 0.005)
    _fix_length(sim, planner, NEW_LENGTH)
    ctx = planner.GetMyContextFromRoot(sim.get_context())
    assert planner.plan_output.Eval(ctx) is old
    sim.AdvanceTo(T_CHANGE + 0.005)
    new = planner.plan_output.Eval(ctx)
    assert new is not old and new.walk.step_length == NEW_LENGTH
    assert new is planner.plan(ctx)
    kept = [fs for fs in old.footsteps if fs.t_lift <= T_CHANGE]
    assert len(kept) == 3 and kept[-1].t_lift < T_CHANGE < kept[-1].t_land
    assert new.footsteps[:3] == old.footsteps[:3]
    for i in range(3, N_STEPS):
        a, b = new.footsteps[i], old.footsteps[i]
        assert (a.side, a.y, a.yaw, a.t_lift, a.t_land) == (b.side, b.y, b.yaw, b.t_lift,
                                                             b.t_land)
        dx = a.x - new.footsteps[i - 1].x
        assert dx == pytest.approx(0.0 if i == N_STEPS - 1 else NEW_LENGTH, abs=1e-15), i
        assert a.x == pytest.approx(_x_changed(i), abs=1e-15)
    np.testing.assert_array_equal(new.step_boundaries(), old.step_boundaries())
    xs_new = [_x_changed(i) for i in range(N_STEPS)]
    xs_old = [_x_straight(i) for i in range(N_STEPS)]
    for t in np.arange(0.0, 13.0, 0.005):
        np.testing.assert_allclose(new.zmp_reference(t), _zmp_by_hand(t, xs_new), atol=1e-12)
        if t <= 4.5:
            np.testing.assert_allclose(new.zmp_reference(t), _zmp_by_hand(t, xs_old),
                                       atol=1e-12)
    assert new.zmp_reference(4.7)[0] == pytest.approx(0.19, abs=1e-12)  # old: 0.16
    assert old.zmp_reference(4.7)[0] == pytest.approx(0.16, abs=1e-12)


def test_the_preview_window_follows_the_change():
    """The ZmpReference window (N = 150 ticks) read at 3.29 s holds the old
    footsteps' reference by hand at ticks 329…479; at 3.31 s (after the
    change) the new footsteps' at ticks 331…481, e.g. 0.19 m at 4.70 s
    (the old plan's 0.16 m) and the DS ramp at 4.55 s one third of the way
    from (0.12, 0.05) to (0.19, −0.05) m."""
    sim, planner, ref = _planner_and_reference()
    ctx = ref.GetMyContextFromRoot(sim.get_context())

    def window(t_now):
        w = ref.zmp_ref_window_output.Eval(ctx)
        return np.c_[w[:151], w[151:]], (np.arange(151) + round(t_now / T)) * T

    sim.AdvanceTo(3.29)
    w, ts = window(3.29)
    xs_old = [_x_straight(i) for i in range(N_STEPS)]
    np.testing.assert_allclose(w, [_zmp_by_hand(t, xs_old) for t in ts], atol=1e-12)
    _fix_length(sim, planner, NEW_LENGTH)
    sim.AdvanceTo(3.31)
    w, ts = window(3.31)
    xs_new = [_x_changed(i) for i in range(N_STEPS)]
    np.testing.assert_allclose(w, [_zmp_by_hand(t, xs_new) for t in ts], atol=1e-12)
    k = round((4.70 - 3.31) / T)
    assert w[k] == pytest.approx([0.19, -0.05], abs=1e-12)
    k = round((4.55 - 3.31) / T)
    assert w[k] == pytest.approx([0.12 + 0.07 / 3, 0.05 - 0.1 / 3], abs=1e-12)


def test_the_plan_output_is_computed_only_when_the_plan_changes():
    """With the window logged every tick for 3 s (300 ticks) the plan output
    is computed once and the ZmpReference samples its reference once; the
    change at the tick of 3.30 s computes each once more (at the log of
    3.31 s, the first after the update), and 2 s of ticks after it (the
    command held) neither again."""
    sim, planner, ref = _planner_and_reference()
    sim.AdvanceTo(3.0)
    assert (planner.calls, ref.samplings) == (1, 1)
    sim.AdvanceTo(T_CHANGE - 0.005)
    _fix_length(sim, planner, NEW_LENGTH)
    sim.AdvanceTo(T_CHANGE + 0.015)
    assert (planner.calls, ref.samplings) == (2, 2)
    sim.AdvanceTo(5.3)
    assert (planner.calls, ref.samplings) == (2, 2)


def test_the_plan_is_an_immutable_snapshot():
    """A copy and a deep copy of the plan are the plan itself; its
    attributes and arrays cannot be set; a negative step length is refused
    by replan and by the planner in one line."""
    plan = FootstepPlan(WALK, DURATION)
    assert copy.copy(plan) is plan and copy.deepcopy(plan) is plan
    with pytest.raises(AttributeError, match="immutable"):
        plan.footsteps = ()
    with pytest.raises(ValueError, match="read-only"):
        plan.step_boundaries()[0] = 1.0
    with pytest.raises(ValueError, match="step_length must be >= 0 m"):
        plan.replan(2.0, step_length=-0.01)
    planner = FootstepPlanner(WALK, DURATION)
    with pytest.raises(ValueError, match="footstep_planner: step_length must be >= 0 m"):
        planner.replan(plan, 2.0, -0.01)


def test_a_closed_loop_reduced_walk_through_a_change():
    """The reduced diagram (paper profile, no load, 10 s), its planner
    commanded 0.05 m (from 0.03 m) before the tick at 4.0 s: the robot does
    not fall; the final plan (RunResult's) keeps footsteps 0–3 (lifted by
    4.0 s) at 0.03 m and advances every later one but the last by 0.05 m; in
    the middle of each single support from 5 s on the true ZMP is within
    0.1 mm of the new stance ankle plus the 15 mm forward offset (the old
    plan's ankles are 20 mm and more behind)."""
    s = parse_scenario("profile: paper\nmodel: reduced\nduration: 10.0\n"
                       "load: {mass_kg: 0.0}\n")
    built = make_diagram(s)
    sim = Simulator(built.diagram)
    sim.Initialize()
    sim.AdvanceTo(3.995)
    _fix_length(sim, built.planner, 0.05)
    sim.AdvanceTo(s.duration)
    plan = built.plan_in(sim.get_context())
    t, data = built.log.read(sim.get_context())
    zmp = data["zmp_true"]
    assert reduced_fall_time(t, zmp, plan) is None
    xs = [fs.x for fs in plan.footsteps]
    assert len(xs) == 14
    np.testing.assert_allclose(np.diff([0.0, *xs[:4]]), [0.03] * 4, atol=1e-15)
    np.testing.assert_allclose(np.diff(xs[3:]), [0.05] * 9 + [0.0], atol=1e-15)
    checked = 0
    for i, fs in enumerate(plan.footsteps):
        t_mid = fs.t_lift + 0.3  # the middle of its single support
        if 5.0 <= t_mid <= s.duration:
            stance = plan.footsteps[i - 1]
            k = int(np.argmin(np.abs(t - t_mid)))
            assert zmp[0, k] == pytest.approx(stance.x + 0.015, abs=1e-4), i
            assert zmp[1, k] == pytest.approx(stance.y, abs=1e-4), i
            checked += 1
    assert checked >= 6


def test_no_consumer_takes_a_plan(nao_plant):
    """None of the systems that follow the walk (ZmpReference, WalkingIK,
    FsrTare, FsrZmp, FsrFaultDetector, MassEstimator, LoadChangeEstimator, ZmpTrim)
    nor WholeStepMeans has a constructor parameter for a plan or its step
    times; each has an abstract input port named ``plan``. In both built
    diagrams every ``plan`` input is fed by the footstep_planner's ``plan``
    output, and the planner is on the robot side."""
    classes = (ZmpReference, WalkingIK, FsrTare, FsrZmp, FsrFaultDetector, MassEstimator,
               LoadChangeEstimator, WholeStepMeans, ZmpTrim)
    for cls in classes:
        params = inspect.signature(cls.__init__).parameters.values()
        for p in params:
            assert p.name not in ("plan", "step_times", "steps", "footsteps"), \
                (cls.__name__, p.name)
            assert "FootstepPlan" not in str(p.annotation), (cls.__name__, p.name)
    plant, nao = nao_plant
    half = WALK.foot_width / 2
    systems = [ZmpReference(T, 10, 1.0), FsrTare(), FsrZmp(plant, nao),
               FsrFaultDetector(), MassEstimator(MassEstimatorConfig()),
               LoadChangeEstimator(MassEstimatorConfig(mode="changes")),
               ZmpTrim(ZmpTrimConfig(enabled=True), T),
               WalkingIK(plant, nao, WalkingIKConfig(),
                         initial_feet={"L": (0.0, half, 0.0), "R": (0.0, -half, 0.0)})]
    for system in systems:
        port = system.GetInputPort("plan")
        assert port.get_data_type() == PortDataType.kAbstractValued
    from cartpush_drake.diagrams import multibody, reduced

    for name, sides, n_plan in (("study_robustness", multibody.SIDES, 7),
                                ("reduced_observer_auto", reduced.SIDES, 2)):
        diagram = make_diagram(load_scenario(name)).diagram
        fed = [(dst.get_name(), src.get_name(), src.get_output_port(j).get_name())
               for (dst, i), (src, j) in diagram.connection_map().items()
               if dst.get_input_port(i).get_name() == "plan"]
        assert len(fed) == n_plan, (name, fed)
        assert all(s == "footstep_planner" and port == "plan" for _, s, port in fed)
        assert "footstep_planner" in sides.robot


def test_the_plan_memoises_its_samplings():
    """A plan computes a memoised value once per key (the consumers' sampled
    ZMP reference and swing intervals: Drake re-evaluates their cache entries
    whenever the planner's state is touched); the swing intervals are the
    same read-only array on every call, equal to a construction by hand, and
    a re-planned plan starts with an empty memo."""
    plan = FootstepPlan(WalkConfig(), 6.0)
    calls = []
    assert plan.memo("k", lambda: calls.append(1) or 42) == 42
    assert plan.memo("k", lambda: calls.append(1) or 43) == 42
    assert calls == [1]
    iv = plan.swing_intervals("L", 0.2)
    assert plan.swing_intervals("L", 0.2) is iv
    assert not iv.flags.writeable
    left = [fs for fs in plan.footsteps if fs.side == "L"]
    d = left[0].t_land - left[0].t_lift
    assert iv[0, 0] == pytest.approx(left[0].t_lift + 0.2 * d, abs=1e-12)
    assert iv[0, 1] == pytest.approx(left[0].t_land - 0.2 * d, abs=1e-12)
    new = plan.replan(3.0, step_length=0.06)
    assert new.memo("k", lambda: 7) == 7
