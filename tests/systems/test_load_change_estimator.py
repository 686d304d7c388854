"""LoadChangeEstimator: the step classification (change, continuation, same
level, disturbed step) checked by hand on synthetic step means, its ports,
and one run of the system on a piecewise-constant push."""

import math

import numpy as np
import pytest
from helpers import StepTimes, ports
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource, Sine

from cartpush_drake.systems.load_change_estimator import SEGMENT_SIZE, LoadChangeEstimator
from cartpush_drake.systems.mass_estimator import MassEstimatorConfig

MU_G = 0.07 * 9.81
STEPS = np.arange(0.0, 30.0, 0.75)


def _states(dut):
    ref = np.array([math.nan, 0.0, 0.0, 0.0, 0.0, 0.0])
    return np.zeros(SEGMENT_SIZE), ref, np.array([0.0, 0.0, 0.0, math.nan])


def _classify(dut, means, disturbed=(), acc=None):
    seg, ref, out = _states(dut)
    history = []
    for k, f in enumerate(means):
        a = 0.0 if acc is None else acc[k]
        dut.close_step(f, a, 0.75 * (k + 1), seg, ref, out, disturbed=k in disturbed)
        history.append(out.copy())
    return seg, ref, out, history


def test_ports_and_config():
    """Named ports of the documented sizes; the mode and threshold are validated."""
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes"))
    ins, outs = ports(dut)
    assert ins == {"force_estimate": 2, "com_plan": 6, "compensating": 1, "sample_weight": 1,
                   "plan": 0, "hand_position": 2}  # plan: abstract
    assert outs == {"mass_estimate": 1, "estimate_count": 1, "change_count": 1,
                    "change_time": 1, "baseline_known": 1}
    with pytest.raises(ValueError):
        MassEstimatorConfig(mode="cusum").validate()
    with pytest.raises(ValueError):
        MassEstimatorConfig(change_threshold_kg=0.0).validate()


def test_a_step_change_by_hand():
    """Empty-cart level 1.0 N for 3 steps, then +5 kg (1 + 5 mu g N): one
    change at the 4th step, the estimate (F̄ − F̄₀)/(mu g) = 5 kg exactly, and
    later steps of the same level refine it without another change."""
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes"))
    f5 = 1.0 + 5 * MU_G
    seg, ref, out, hist = _classify(dut, [1.0, 1.02, 0.98, f5, f5 + 0.02, f5 - 0.02])
    assert [h[2] for h in hist] == [0, 0, 0, 1, 1, 1]  # change_count
    assert ref[0] == pytest.approx(1.0)  # the empty cart: the level before the change
    assert hist[3][0] == pytest.approx(5.0)
    assert out[0] == pytest.approx(5.0)
    assert out[3] == pytest.approx(4 * 0.75)  # the change time: the end of the 4th step


def test_a_partial_first_step_is_a_continuation():
    """A load put on in the last 20 % of a step: that step reads 20 % of the
    change (a change, estimate 1 kg), the next one all of it: a continuation,
    not a second change, and the estimate becomes the full 5 kg."""
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes"))
    f5 = 1.0 + 5 * MU_G
    _, _, out, hist = _classify(dut, [1.0, 1.0, 1.0 + 0.2 * 5 * MU_G, f5, f5])
    assert [h[2] for h in hist] == [0, 0, 1, 1, 1]
    assert hist[2][0] == pytest.approx(1.0)
    assert out[0] == pytest.approx(5.0)


def test_a_confirmed_change_is_published_by_the_step_after_it():
    """``publish_confirmed``, counted by ``estimate_count`` (out[1]): a load
    put on in the last 20 % of a step is a change there (the level reads
    1 kg) but unpublished; the next step, its continuation, publishes the
    full 5 kg, so the first published value is the load's; a change whose
    step was whole (5 kg from a step start) is published by the next step
    with the mean of both (5.01 kg); a one-step outlier (+2 kg, then back)
    publishes nothing at its own step. Without the flag the partial step
    publishes 1 kg at once."""
    f5 = 1.0 + 5 * MU_G
    partial = [1.0, 1.0, 1.0 + 0.2 * 5 * MU_G, f5, f5]
    on = LoadChangeEstimator(MassEstimatorConfig(mode="changes", publish_confirmed=True))
    _, _, _, hist = _classify(on, partial)
    assert [h[2] for h in hist] == [0, 0, 1, 1, 1]  # change_count
    assert [h[1] for h in hist] == [0, 0, 0, 1, 2]  # estimate_count
    assert hist[3][0] == pytest.approx(5.0)
    _, _, _, off = _classify(LoadChangeEstimator(MassEstimatorConfig(mode="changes")), partial)
    assert [h[1] for h in off] == [0, 0, 1, 2, 3] and off[2][0] == pytest.approx(1.0)
    _, _, _, whole = _classify(on, [1.0, 1.0, f5, f5 + 0.02 * MU_G])
    assert [h[1] for h in whole] == [0, 0, 0, 1]
    assert whole[3][0] == pytest.approx(5.01)
    _, _, _, outlier = _classify(on, [1.0, 1.0, 1.0, 1.0 + 2 * MU_G, 1.0])
    assert [h[2] for h in outlier] == [0, 0, 0, 1, 2]
    assert [h[1] for h in outlier] == [0, 0, 0, 0, 0]


def test_removal_and_small_deviations():
    """Deviations below the threshold (0.4 kg × mu g) are the same level; a
    removal (back to the empty level) is a change with estimate 0."""
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes"))
    h = 0.4 * MU_G
    f3 = 1.0 + 3 * MU_G
    _, _, out, hist = _classify(dut, [1.0, 1.0 + 0.9 * h, f3, f3, 1.0, 1.0])
    assert [h_[2] for h_ in hist] == [0, 0, 1, 1, 2, 2]
    assert out[0] == pytest.approx(0.0, abs=1e-9)


def test_disturbed_steps_are_left_out():
    """Steps during the controller's own compensation are neither changes nor
    part of the level: a 2 N dip then a 1 N rise while compensating leave the
    level and the change count as they were (a rise right after the change
    would still be a continuation)."""
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes"))
    f5 = 1.0 + 5 * MU_G
    _, _, out, hist = _classify(dut, [1.0, 1.0, f5, f5 - 2.0, f5 + 1.0, f5],
                                disturbed=(3, 4))
    assert [h[2] for h in hist] == [0, 0, 1, 1, 1, 1]
    assert out[0] == pytest.approx(5.0)


def test_calibration_gives_the_absolute_load_from_the_first_step():
    """With a calibration (F̄₀ known) the very first step of a loaded cart is a
    change and gives its absolute load."""
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes"), baseline=(1.0, 0.1))
    seg, ref, out = np.zeros(SEGMENT_SIZE), np.array([1.0, 1.0, 0.0, 0.0, 0.0, 0.0]), np.zeros(4)
    dut.close_step(1.0 + 4 * MU_G, 0.0, 0.75, seg, ref, out)
    assert out[2] == 1 and out[0] == pytest.approx(4.0) and out[1] == 1


def test_the_planned_acceleration_enters_eq3():
    """A start-up step in which the CoM plan accelerates by 0.07 m/s² pushes
    (m_c + m)(mu g + 0.07) + bias: with the cart's own mass 1.4 kg and a
    calibrated bias the 5 kg load reads 5 kg in that step and in the steady
    steps after it (no change between them), as eq. (3) with ẍ says."""
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes"),
                              baseline=(1.4 * MU_G + 0.2, 0.0), cart_mass=1.4)
    seg, out = np.zeros(SEGMENT_SIZE), np.zeros(4)
    ref = np.array([1.4 * MU_G + 0.2, 1.0, 0.0, 0.0, 0.0, 0.0])
    for a in (0.07, 0.0, 0.0):
        dut.close_step(6.4 * (MU_G + a) + 0.2, a, 0.75, seg, ref, out)
        assert out[0] == pytest.approx(5.0)
    assert out[2] == 1  # the loaded start only


def test_the_system_on_a_piecewise_constant_push():
    """In a diagram at 10 ms: a push of 1 N plus a 2 N step at 6.0 s (a step
    boundary) with a sinusoidal ripple of one step period: one change, found
    at the end of the first step after it, estimate 2/(mu g) kg."""
    builder = DiagramBuilder()
    cfg = MassEstimatorConfig(mode="changes", skip_steps=0)
    dut = builder.AddSystem(LoadChangeEstimator(cfg))
    steps = builder.AddSystem(ConstantValueSource(AbstractValue.Make(StepTimes(STEPS))))
    builder.Connect(steps.get_output_port(), dut.plan_input)
    ripple = builder.AddSystem(Sine([0.5, 0.0], [2 * math.pi / 0.75] * 2, [0.0, 0.0], 2))
    from pydrake.systems.primitives import Adder

    level = builder.AddSystem(ConstantVectorSource([1.0, 0.0]))
    total = builder.AddSystem(Adder(2, 2))
    builder.Connect(ripple.get_output_port(0), total.get_input_port(0))
    builder.Connect(level.get_output_port(), total.get_input_port(1))
    builder.Connect(total.get_output_port(), dut.force_estimate_input)
    comp = builder.AddSystem(ConstantVectorSource([0.0]))
    builder.Connect(comp.get_output_port(), dut.compensating_input)
    plan = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
    builder.Connect(plan.get_output_port(), dut.com_plan_input)
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = diagram.GetMutableSubsystemContext(level, sim.get_mutable_context())
    sim.AdvanceTo(6.0)
    level.get_mutable_source_value(ctx).SetFromVector([3.0, 0.0])
    sim.AdvanceTo(9.0)
    dctx = dut.GetMyContextFromRoot(sim.get_context())
    assert dut.change_count_output.Eval(dctx)[0] == 1
    assert dut.change_time_output.Eval(dctx)[0] == pytest.approx(6.75, abs=0.011)
    assert dut.mass_estimate_output.Eval(dctx)[0] == pytest.approx(2.0 / MU_G, rel=0.01)


def test_the_threshold_follows_a_noisy_walk():
    """With ``change_sigma_factor`` 3 a level whose steps scatter by about
    ±0.35 kg (σ = 0.31 kg of eq. 3, below the 0.4 kg threshold) does not take
    a 0.8 kg outlier for a change (the fixed threshold does), while a 5 kg
    load is still one change with its estimate."""
    level = (0.0, 0.2, -0.2, 0.35, -0.35, 0.35, -0.35)
    assert 3 * np.std(level, ddof=1) == pytest.approx(0.92, abs=0.01)
    noisy = [1.0 + d * MU_G for d in (*level, 0.8)]
    f5 = 1.0 + 5 * MU_G
    calibrated = (1.0, 0.0)
    fixed = LoadChangeEstimator(MassEstimatorConfig(mode="changes"), baseline=calibrated)
    adaptive = LoadChangeEstimator(MassEstimatorConfig(mode="changes", change_sigma_factor=3.0),
                                   baseline=calibrated)

    def run(dut, means):
        seg, ref, out = _states(dut)
        ref[:] = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0]
        counts = []
        for k, f in enumerate(means):
            dut.close_step(f, 0.0, 0.75 * (k + 1), seg, ref, out)
            counts.append(out[2])
        return counts, out

    counts, _ = run(fixed, noisy)
    assert counts[-1] >= 1  # the fixed threshold fires on the noise
    counts, _ = run(adaptive, noisy)
    assert counts[-1] == 0
    counts, out = run(adaptive, noisy[:-1] + [f5, f5])
    assert counts[-2:] == [1, 1]
    assert out[0] == pytest.approx(5.0)


def test_left_and_right_steps_are_compared_with_their_own_side():
    """A walk whose left and right steps push differently (0.3, then 0.6 kg
    of eq. 3 apart, a lopsided robot) is one level when each step is compared
    with the level of its own side (no change, the estimate the balanced mean
    of both sides); taken as one side, the same steps make changes."""
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes"), baseline=(1.0, 0.0))
    odd = [0.3, 0.45, 0.6, 0.6]
    means = [1.0 + (odd[k // 2] if k % 2 else 0.0) * MU_G for k in range(8)]

    def run(steps):
        seg, ref, out = _states(dut)
        ref[:] = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0]
        for k, f in zip(steps, means, strict=True):
            dut.close_step(f, 0.0, 0.75 * (k + 1), seg, ref, out, step=k)
        return out

    out = run(range(8))
    assert out[2] == 0
    assert out[0] == pytest.approx(0.5 * np.mean(odd))
    assert run([0] * 8)[2] >= 1


def test_an_untested_first_side_step_before_a_change_leaves_the_baseline():
    """Per side, without a calibration: the first step of the second side
    joins the level untested. When the load came on during that step (here a
    fifth of a 5 kg load's push) and the next step is the change, that step is
    taken out of the empty-cart level again: the baseline is the one empty
    step (1.0 N), and the load of the following steps is exact (5 kg)."""
    config = MassEstimatorConfig(mode="changes", change_per_side=True,
                                 change_threshold_kg=0.6)
    dut = LoadChangeEstimator(config)
    full = 1.0 + 5.0 * MU_G
    means = [1.0, 1.0 + 0.2 * 5.0 * MU_G] + [full] * 6
    seg, ref, out = _states(dut)
    for k, f in enumerate(means):
        dut.close_step(f, 0.0, 0.75 * (k + 1), seg, ref, out, step=k)
    assert ref[0] == pytest.approx(1.0)
    assert out[2] == 1
    assert out[0] == pytest.approx(5.0)


@pytest.mark.parametrize("provisional", [False, True])
def test_a_provisional_first_step_leaves_the_level_once_its_side_has_another(provisional):
    """The walk's first step pushes 0.4 kg of eq. 3 more than the walk (the
    cart leaving rest), then 5 empty steps and 4 kg from step 6. Provisional,
    the first step leaves the empty-cart level when the next even step joins
    it: the baseline is the walk's 1.0 N and the load exact (4 kg); kept, the
    baseline carries a third of the start-up (3 even steps, one of them the
    start-up) and the load reads low."""
    config = MassEstimatorConfig(mode="changes", change_per_side=True,
                                 change_threshold_kg=0.6, first_step_provisional=provisional,
                                 skip_steps=0)
    dut = LoadChangeEstimator(config)
    means = [1.0 + 0.4 * MU_G] + [1.0] * 5 + [1.0 + 4.0 * MU_G] * 6
    seg, ref, out = _states(dut)
    for k, f in enumerate(means):
        dut.close_step(f, 0.0, 0.75 * (k + 1), seg, ref, out, step=k)
    assert out[2] == 1
    if provisional:
        assert ref[0] == pytest.approx(1.0)
        assert out[0] == pytest.approx(4.0)
    else:
        assert ref[0] == pytest.approx(1.0 + 0.5 * 0.4 * MU_G / 3)
        assert out[0] < 3.95


def test_a_provisional_first_step_is_the_level_when_the_load_comes_first():
    """Provisional first step, per side: the load (5 kg) comes on during the
    second step (a fifth of it) and is whole from the third: the change is
    found at the third step against the first (the only empty step), the
    second (untested) step leaves the level, and the load is exact."""
    config = MassEstimatorConfig(mode="changes", change_per_side=True,
                                 change_threshold_kg=0.6, first_step_provisional=True,
                                 skip_steps=0)
    dut = LoadChangeEstimator(config)
    means = [1.0, 1.0 + 0.2 * 5.0 * MU_G] + [1.0 + 5.0 * MU_G] * 6
    seg, ref, out = _states(dut)
    for k, f in enumerate(means):
        dut.close_step(f, 0.0, 0.75 * (k + 1), seg, ref, out, step=k)
    assert ref[0] == pytest.approx(1.0)
    assert out[2] == 1 and out[0] == pytest.approx(5.0)


def test_a_step_below_the_uncalibrated_level_restarts_it():
    """Without a calibration the cart starts empty, so its push cannot fall
    below the empty cart's: two start-up steps 1 kg of eq. 3 above the walk,
    then the walk (1.0 N) and 3 kg from step 8. The fall at the 3rd step is
    no change (the change counter stays 0 until the load); the level restarts
    there, the baseline is the walk's 1.0 N and the load exact."""
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes", skip_steps=0))
    means = [1.0 + MU_G] * 2 + [1.0] * 6 + [1.0 + 3.0 * MU_G] * 6
    seg, ref, out = _states(dut)
    changes = []
    for k, f in enumerate(means):
        dut.close_step(f, 0.0, 0.75 * (k + 1), seg, ref, out, step=k)
        changes.append(int(out[2]))
    assert changes == [0] * 8 + [1] * 6
    assert ref[0] == pytest.approx(1.0)
    assert out[0] == pytest.approx(3.0)


def test_a_new_level_learns_its_own_side_offset():
    """The left-right offset grows with the load (a loaded cart makes the
    lopsided walk more lopsided): empty, odd steps push 1.3 kg (of eq. 3)
    less than even steps; with 5 kg on, 2.6 kg less. After the change the
    first step of the other side joins the new level untested (the old offset
    does not hold), so the loaded walk is one change and no more, and the
    estimate is the loaded walk's balanced mean less the empty walk's
    (5 + 0.65 kg); with the empty walk's offset kept, the even steps of the
    loaded walk would read as another change."""
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes", change_per_side=True))
    seg, ref, out = _states(dut)
    empty = [0.0 if k % 2 == 0 else -1.3 for k in range(8)]
    loaded = [6.3 if k % 2 == 0 else 3.7 for k in range(8, 16)]
    for k, x in enumerate(empty + loaded):
        dut.close_step(1.0 + x * MU_G, 0.0, 0.75 * (k + 1), seg, ref, out, step=k)
    assert out[2] == 1  # one change
    assert ref[0] == pytest.approx(1.0 - 0.65 * MU_G)  # the empty level, both sides
    assert out[0] == pytest.approx(5.0 + 0.65)  # loaded balanced mean less the empty one


def _pair_walk(pair_factor: float):
    """Even steps 0.7 N, odd 0.95 N with one odd outlier of 1.30 N (step 3),
    then 0.8 kg of eq. 3 (0.55 N) from step 8; per side, σ factor 5, no
    calibration. Returns the change counts per step and the last state."""
    config = MassEstimatorConfig(mode="changes", change_per_side=True, skip_steps=0,
                                 change_threshold_kg=0.6, change_sigma_factor=5.0,
                                 first_step_provisional=True,
                                 change_pair_sigma_factor=pair_factor)
    dut = LoadChangeEstimator(config)
    d = 0.8 * MU_G
    means = [0.7, 0.95, 0.7, 1.30, 0.7, 0.95, 0.7, 0.95] + [0.7 + d, 0.95 + d] * 5
    seg, ref, out = _states(dut)
    counts = []
    for k, f in enumerate(means):
        dut.close_step(f, 0.0, 0.75 * (k + 1), seg, ref, out, step=k)
        counts.append(int(out[2]))
    return counts, ref, out


def test_two_steps_beyond_the_pair_threshold_are_a_change():
    """One outlier step raises the scatter so that 5σ (0.68 N, from the
    pooled sum of squares by hand: σ² = 0.0919 / 5 N²) exceeds a 0.8 kg load's
    0.55 N: without the pair test the load joins the level step by step and
    is never a change. With ``change_pair_sigma_factor`` 2.5 the first loaded
    step (0.55 N beyond its side's level, more than max(0.6 kg, 2.5σ)) is
    pending and the second (0.46 N beyond its side's level) makes the change
    at the first; the baseline is the level without them (the mean of the
    sides' means) and the load the loaded steps' side-balanced mean less it."""
    d = 0.8 * MU_G
    sigma = math.sqrt(np.var([0.95, 1.30, 0.95, 0.95]) * 4 / 5)
    assert 5 * sigma == pytest.approx(0.678, abs=1e-3) and 5 * sigma > d
    assert 2.5 * sigma < 0.6 * MU_G < d
    counts, _, out = _pair_walk(0.0)
    assert counts[-1] == 0 and out[0] == 0.0
    counts, ref, out = _pair_walk(2.5)
    assert counts == [0] * 9 + [1] * 9
    base = 0.5 * (0.7 + np.mean([0.95, 1.30, 0.95, 0.95]))
    assert ref[0] == pytest.approx(base)
    assert out[0] == pytest.approx((0.5 * (0.7 + 0.95) + d - base) / MU_G)


@pytest.mark.parametrize("second", [0.9, -0.9])
def test_the_pair_test_needs_both_steps_on_the_same_side_of_the_level(second):
    """Calibrated, per side, σ = 0.287 kg (5σ = 1.44 kg, 2.5σ = 0.72 kg): a
    step 0.825 kg above its side's level followed by one 0.825 kg below its
    own (a high and a low outlier) is no change; followed by one as far above
    it is one (the pair)."""
    config = MassEstimatorConfig(mode="changes", change_per_side=True, skip_steps=0,
                                 change_threshold_kg=0.6, change_sigma_factor=5.0,
                                 change_pair_sigma_factor=2.5)
    dut = LoadChangeEstimator(config, baseline=(1.0, 0.0))
    scatter = [0.0, 0.0, 0.3, -0.3, -0.3, 0.3, 0.3, -0.3]
    even, odd = scatter[0::2], scatter[1::2]
    sigma = math.sqrt((np.var(even) * 4 + np.var(odd) * 4) / 6)
    assert 2.5 * sigma < 0.825 < 5 * sigma
    means = [1.0 + s * MU_G for s in scatter] + [1.0 + (0.075 + 0.9) * MU_G,
                                                 1.0 + (-0.075 + second) * MU_G]
    seg, ref, out = _states(dut)
    ref[:] = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0]
    for k, f in enumerate(means):
        dut.close_step(f, 0.0, 0.75 * (k + 1), seg, ref, out, step=k)
    assert out[2] == (1 if second > 0 else 0)


@pytest.mark.parametrize("steps", [1, 2])
def test_two_provisional_steps_leave_the_start_up_out_of_the_baseline(steps):
    """The walk's second step (its first odd one) pushes 0.4 kg of eq. 3
    more than the walk (the cart still leaving rest), then 4 kg from step 6.
    With ``provisional_steps`` 2 it leaves the empty-cart level when the next
    odd step joins: the baseline is the walk's 1.0 N and the load exact; with
    1 the odd side's mean carries a third of it (half of that in the
    baseline) and the load reads 0.4 / 6 kg low."""
    config = MassEstimatorConfig(mode="changes", change_per_side=True, skip_steps=0,
                                 change_threshold_kg=0.6, first_step_provisional=True,
                                 provisional_steps=steps)
    dut = LoadChangeEstimator(config)
    means = [1.0, 1.0 + 0.4 * MU_G] + [1.0] * 4 + [1.0 + 4.0 * MU_G] * 6
    seg, ref, out = _states(dut)
    for k, f in enumerate(means):
        dut.close_step(f, 0.0, 0.75 * (k + 1), seg, ref, out, step=k)
    assert out[2] == 1
    if steps == 2:
        assert ref[0] == pytest.approx(1.0)
        assert out[0] == pytest.approx(4.0)
    else:
        assert ref[0] == pytest.approx(1.0 + 0.5 * 0.4 * MU_G / 3)
        assert out[0] == pytest.approx(4.0 - 0.4 / 6)


def test_the_pair_and_provisional_settings_are_validated():
    """``provisional_steps`` outside {1, 2} and a pair factor outside [0, 10]
    are one-line errors."""
    with pytest.raises(ValueError, match="provisional_steps"):
        MassEstimatorConfig(provisional_steps=3).validate()
    with pytest.raises(ValueError, match="change_pair_sigma_factor"):
        MassEstimatorConfig(change_pair_sigma_factor=-1.0).validate()


@pytest.mark.parametrize("provisional", [False, True])
def test_a_blend_step_leaves_the_level_once_its_side_has_a_whole_step(provisional):
    """Calibrated (B = 1 N), per side, a walk whose odd steps push 0.3 kg of
    eq. 3 more (5.8 against 5.0 kg under the load). 5 kg comes on late in
    step 6 (it reads 2 kg: a change); step 7, the first of the compensation's
    blend (disturbed), reads 4.8 kg on the odd side, beyond the change: a
    continuation, and the odd side's only step; steps 8–9 are disturbed and
    left out. With ``blend_step_provisional`` the first whole odd step (11,
    5.8 kg) joins in its place: one change, the estimate the side-balanced
    5.4 kg from step 11 on. Without it, step 11 is 1 kg above the blend
    step's 4.8 kg: a second change (a false trigger)."""
    config = MassEstimatorConfig(mode="changes", change_per_side=True, skip_steps=0,
                                 change_threshold_kg=0.6,
                                 blend_step_provisional=provisional)
    dut = LoadChangeEstimator(config, baseline=(1.0, 0.0))
    kg = [0.0, 0.3] * 3 + [2.0, 4.8, 5.0, 5.8] + [5.0, 5.8] * 4
    seg, ref, out = _states(dut)
    ref[:] = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0]
    counts, estimates = [], []
    for k, m in enumerate(kg):
        dut.close_step(1.0 + m * MU_G, 0.0, 0.75 * (k + 1), seg, ref, out,
                       disturbed=k in (7, 8, 9), step=k)
        counts.append(int(out[2]))
        estimates.append(float(out[0]))
    assert counts[6] == 1 and estimates[7] == pytest.approx(4.8)
    if provisional:
        assert counts[-1] == 1
        assert estimates[11:] == pytest.approx([5.4] * (len(kg) - 11))
    else:
        assert counts[11] == 2


def test_the_mass_calibration_maps_the_published_estimate():
    """With ``mass_calibration`` [[1.8, 2], [4.1, 4]] the estimator publishes
    its estimate mapped through those pairs: a raw estimate of 0.9 kg is
    published as 1.0 kg (half way to the first pair), 2.95 kg as 3.0 kg,
    8.2 kg as 8.0 kg (proportional beyond the last pair), in both modes;
    without pairs as estimated. A bad
    calibration is a one-line ValueError."""
    from cartpush_drake.estimation import calibrated_mass
    from cartpush_drake.systems.load_change_estimator import _MASS

    pts = [[1.8, 2.0], [4.1, 4.0]]
    assert calibrated_mass(0.9, pts) == pytest.approx(1.0, rel=1e-12)
    assert calibrated_mass(2.95, pts) == pytest.approx(3.0, rel=1e-12)
    assert calibrated_mass(8.2, pts) == pytest.approx(8.0, rel=1e-12)
    assert calibrated_mass(-0.9, pts) == pytest.approx(-1.0, rel=1e-12)
    assert calibrated_mass(2.95, []) == 2.95
    dut = LoadChangeEstimator(MassEstimatorConfig(mode="changes", mass_calibration=pts))
    ctx = dut.CreateDefaultContext()
    out = ctx.get_discrete_state(dut._out_index).get_mutable_value()
    out[_MASS] = 2.95
    assert dut.mass_estimate_output.Eval(ctx)[0] == pytest.approx(3.0, rel=1e-12)
    plain = LoadChangeEstimator(MassEstimatorConfig(mode="changes"))
    pctx = plain.CreateDefaultContext()
    pctx.get_discrete_state(plain._out_index).get_mutable_value()[_MASS] = 2.95
    assert plain.mass_estimate_output.Eval(pctx)[0] == 2.95
    from cartpush_drake.systems.mass_estimator import MassEstimator

    win = MassEstimator(MassEstimatorConfig(mass_calibration=pts))  # the paper's windows
    wctx = win.CreateDefaultContext()
    wctx.get_discrete_state(win._est_index).get_mutable_value()[3] = 8.2
    assert win.mass_estimate_output.Eval(wctx)[0] == pytest.approx(8.0, rel=1e-12)
    for bad in ([[2.0, 2.0], [1.0, 4.0]], [[1.8, -2.0]], [[1.8]]):
        with pytest.raises(ValueError, match="estimator.mass_calibration") as e:
            MassEstimatorConfig(mode="changes", mass_calibration=bad).validate()
        assert "\n" not in str(e.value)
