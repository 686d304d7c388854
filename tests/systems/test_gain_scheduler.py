"""Unit tests of the reduced-diagram LeafSystems: ports, and one update against
hand-computed values."""

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator

from cartpush_drake.dynamics import GRAVITY, LeverArmConfig
from cartpush_drake.gait import FootstepPlan, WalkConfig
from cartpush_drake.preview import GainTable, PreviewConfig, compute_preview_gains
from cartpush_drake.systems.cart_lipm_plant import CartLipmConfig, CartLipmPlant
from cartpush_drake.systems.force_observer import ForceObserver, ForceObserverConfig
from cartpush_drake.systems.gain_scheduler import GainScheduler, SchedulerConfig
from cartpush_drake.systems.mass_estimator import MassEstimator, MassEstimatorConfig
from cartpush_drake.systems.preview_controller import PreviewController
from cartpush_drake.systems.zmp_reference import ZmpReference

CONFIG = PreviewConfig()
TABLE = GainTable(CONFIG)


def _ports(system):
    ins = {system.get_input_port(i).get_name(): system.get_input_port(i).size()
           for i in range(system.num_input_ports())}
    outs = {system.get_output_port(i).get_name(): system.get_output_port(i).size()
            for i in range(system.num_output_ports())}
    return ins, outs


def test_zmp_reference_window_and_offset():
    """The window holds the plan at ticks k..k+N plus the offset; zmp_ref has no offset."""
    plan = FootstepPlan(WalkConfig(), 5.0)
    dut = ZmpReference(plan, 0.01, 150, 5.0)
    ins, outs = _ports(dut)
    assert ins == {"zmp_offset": 2}
    assert outs == {"zmp_ref_window": 302, "zmp_ref": 2}
    ctx = dut.CreateDefaultContext()
    ctx.SetTime(1.0)
    dut.zmp_offset_input.FixValue(ctx, [0.01, -0.002])
    w = dut.zmp_ref_window_output.Eval(ctx)
    k = np.arange(100, 251) * 0.01
    expected = plan.zmp_reference(k)
    np.testing.assert_allclose(w[:151], expected[:, 0] + 0.01)
    np.testing.assert_allclose(w[151:], expected[:, 1] - 0.002)
    np.testing.assert_allclose(dut.zmp_ref_output.Eval(ctx), plan.zmp_reference(1.0))
    # 1.6 s: during the first ZMP ramp onto the right foot (y from 0 to −0.05)
    ctx.SetTime(1.6)
    assert dut.zmp_ref_output.Eval(ctx)[1] == pytest.approx(-0.05 * 0.1 / 0.15)


def test_preview_controller_one_update_by_hand():
    """One 10 ms update equals e = cX − p(k), Σe, u = −GiΣe − GxX − ΣGp p(k+j), X ← AX + bu."""
    gains = compute_preview_gains(CONFIG, 3.0)
    dut = PreviewController(CONFIG, initial_com=(0.01, -0.02))
    ins, outs = _ports(dut)
    assert ins == {"zmp_ref_window": 302, "gains": 0}
    assert outs == {"com_plan": 6, "zmp_plan": 2, "zmp_model": 2}
    ctx = dut.CreateDefaultContext()
    rng = np.random.default_rng(0)
    window = rng.uniform(-0.05, 0.05, 302)
    dut.zmp_ref_window_input.FixValue(ctx, window)
    dut.gains_input.FixValue(ctx, AbstractValue.Make(gains))
    X = np.array([0.01, 0.02, 0.1, -0.02, 0.01, -0.2])
    ctx.SetDiscreteState(0, X)
    ctx.SetDiscreteState(1, [0.003, -0.001])
    new = dut.EvalUniquePeriodicDiscreteUpdate(ctx)
    for a, ax in enumerate((gains.x, gains.y)):
        xa = X[3 * a:3 * a + 3]
        ref = window[151 * a:151 * (a + 1)]
        c = np.array([1.0, 0.0, -ax.z_eff / GRAVITY])
        esum = [0.003, -0.001][a] + c @ xa - ref[0]
        u = -ax.Gi * esum - ax.Gx @ xa - ax.Gp @ ref[1:]
        T = 0.01
        x1 = np.array([[1, T, T * T / 2], [0, 1, T], [0, 0, 1]]) @ xa + np.array(
            [T**3 / 6, T * T / 2, T]) * u
        np.testing.assert_allclose(new.get_vector(0).value()[3 * a:3 * a + 3], x1, rtol=1e-12)
        assert new.get_vector(1).value()[a] == pytest.approx(esum)
        zmp = c @ x1 - (gains.offset_x if a == 0 else 0.0)
        assert new.get_vector(2).value()[a] == pytest.approx(zmp)


def _run_scheduler(config, estimates):
    """Simulate a GainScheduler alone; ``estimates`` is a list of (t, mass, count)."""
    dut = GainScheduler(TABLE, config)
    sim = Simulator(dut)
    ctx = sim.get_mutable_context()
    dut.mass_estimate_input.FixValue(ctx, [0.0])
    dut.estimate_count_input.FixValue(ctx, [0.0])
    out = []
    for t, m, n in estimates:
        sim.AdvanceTo(t)
        dut.mass_estimate_input.FixValue(ctx, [m])
        dut.estimate_count_input.FixValue(ctx, [n])
        out.append((t, dut.scheduled_mass_output.Eval(ctx)[0]))
    return dut, ctx, sim, out


def test_gain_scheduler_time_trigger_ramp():
    """Time trigger with a given mass: smoothstep ramp over 1.5 s, then the offset
    mu m Zc/Mc and the gains of the nearest table entry."""
    cfg = SchedulerConfig(trigger="time", trigger_time=1.0, mass_source="given",
                          given_mass_kg=5.0, mode="nearest")
    dut, ctx, sim, _ = _run_scheduler(cfg, [])
    ins, outs = _ports(dut)
    assert ins == {"mass_estimate": 1, "estimate_count": 1}
    assert outs == {"gains": 0, "scheduled_mass": 1, "zmp_offset": 2, "trigger_time": 1}
    sim.AdvanceTo(0.99)
    assert dut.scheduled_mass_output.Eval(ctx)[0] == 0.0
    assert math.isnan(dut.trigger_time_output.Eval(ctx)[0])
    sim.AdvanceTo(1.75)  # half way through the ramp: smoothstep(0.5) = 0.5
    assert dut.scheduled_mass_output.Eval(ctx)[0] == pytest.approx(2.5, abs=0.05)
    sim.AdvanceTo(3.0)
    assert dut.scheduled_mass_output.Eval(ctx)[0] == pytest.approx(5.0)
    assert dut.trigger_time_output.Eval(ctx)[0] == pytest.approx(1.0)
    g = dut.gains_output.Eval(ctx)
    assert g.x.Gi == pytest.approx(TABLE.entries[5].x.Gi)
    assert dut.zmp_offset_output.Eval(ctx)[0] == pytest.approx(0.07 * 5 * 0.26 / 5.305)


def test_gain_scheduler_ablation_flags():
    """Friction only: offset for 5 kg, gains of 0 kg; inertia only: the reverse."""
    base = dict(trigger="time", trigger_time=0.0, mass_source="given", given_mass_kg=5.0,
                ramp_duration=0.0)
    dut, ctx, sim, _ = _run_scheduler(SchedulerConfig(**base, compensate_inertia=False), [])
    sim.AdvanceTo(0.1)
    assert dut.gains_output.Eval(ctx).x.Gi == pytest.approx(TABLE.entries[0].x.Gi)
    assert dut.zmp_offset_output.Eval(ctx)[0] == pytest.approx(0.07 * 5 * 0.26 / 5.305)
    dut, ctx, sim, _ = _run_scheduler(SchedulerConfig(**base, compensate_friction=False), [])
    sim.AdvanceTo(0.1)
    assert dut.gains_output.Eval(ctx).x.Gi == pytest.approx(TABLE.entries[5].x.Gi)
    assert dut.zmp_offset_output.Eval(ctx)[0] == 0.0


def test_gain_scheduler_auto_trigger_when_stable():
    """Auto: no trigger while estimates scatter; a trigger once 3 agree within 0.3 kg."""
    cfg = SchedulerConfig(trigger="auto", mode="interpolate", ramp_duration=0.5)
    seq = [(1.0, 1.0, 1), (2.0, 3.0, 2), (3.0, 4.8, 3), (4.0, 5.0, 4), (5.0, 4.9, 5)]
    dut, ctx, sim, out = _run_scheduler(cfg, seq)
    sim.AdvanceTo(5.0 + 1.0)
    assert dut.trigger_time_output.Eval(ctx)[0] == pytest.approx(5.0, abs=0.011)
    assert dut.scheduled_mass_output.Eval(ctx)[0] == pytest.approx((4.8 + 5.0 + 4.9) / 3)
    cfg_none = SchedulerConfig(trigger="none")
    dut, ctx, sim, out = _run_scheduler(cfg_none, seq)
    sim.AdvanceTo(6.0)
    assert dut.scheduled_mass_output.Eval(ctx)[0] == 0.0


def test_scheduler_config_rejects_bad_values():
    """Unknown modes and negative masses are errors."""
    for bad in (dict(mode="x"), dict(trigger="x"), dict(mass_source="x"),
                dict(given_mass_kg=-1.0)):
        with pytest.raises(ValueError):
            SchedulerConfig(**bad).validate()


def test_cart_lipm_plant_eq4_and_seeded_noise():
    """The true ZMP is eq. (4) with the true load (0 before load_time), the push is
    eq. (2), and the measurement noise is reproducible per seed."""
    cfg = CartLipmConfig(zmp_noise=0.002, com_noise=0.001, acc_noise=0.05)
    dut = CartLipmPlant(cfg, load_mass=5.0, load_time=2.0, seed=3)
    ins, outs = _ports(dut)
    assert ins == {"com_plan": 6}
    assert outs == {"zmp_true": 2, "zmp_measured": 2, "com_measured": 3,
                    "com_acc_measured": 3, "lever_arm": 1, "push_force_true": 2,
                    "load_mass_true": 1}
    ctx = dut.CreateDefaultContext()
    X = [0.1, 0.2, 0.5, -0.03, 0.0, 0.4]
    dut.com_plan_input.FixValue(ctx, X)
    ctx.SetTime(1.0)
    assert dut.zmp_true_output.Eval(ctx)[0] == pytest.approx(0.1 - 0.26 / GRAVITY * 0.5)
    ctx.SetTime(2.5)
    m, M, Z, mu = 5.0, 5.305, 0.26, 0.07
    expected = 0.1 - (m + M) * Z / (M * GRAVITY) * 0.5 - mu * m * Z / M
    np.testing.assert_allclose(dut.zmp_true_output.Eval(ctx), [expected, -0.03 - Z / GRAVITY * 0.4])
    assert dut.push_force_true_output.Eval(ctx)[0] == pytest.approx(m * 0.5 + mu * m * GRAVITY)
    assert dut.load_mass_true_output.Eval(ctx)[0] == 5.0
    a = dut.zmp_measured_output.Eval(ctx).copy()
    dut2 = CartLipmPlant(cfg, load_mass=5.0, load_time=2.0, seed=3)
    ctx2 = dut2.CreateDefaultContext()
    dut2.com_plan_input.FixValue(ctx2, X)
    ctx2.SetTime(2.5)
    np.testing.assert_array_equal(dut2.zmp_measured_output.Eval(ctx2), a)
    noise = a - dut.zmp_true_output.Eval(ctx)
    assert 0 < np.abs(noise).max() < 0.01


def test_force_observer_moment_balance_by_hand():
    """F = M[g(c − p) − c_z c̈]/z_h; the low-pass passes the first sample, then
    moves by T/(τ+T); the paper's form uses Z_c as the lever arm."""
    dut = ForceObserver(ForceObserverConfig(time_constant=0.09), period=0.01)
    ins, outs = _ports(dut)
    assert ins == {"zmp_measured": 2, "com_measured": 3, "com_acc_measured": 3, "lever_arm": 1}
    assert outs == {"force_raw": 2, "force_estimate": 2}
    ctx = dut.CreateDefaultContext()
    dut.zmp_measured_input.FixValue(ctx, [0.01, 0.02])
    dut.com_measured_input.FixValue(ctx, [0.03, 0.01, 0.25])
    dut.com_acc_measured_input.FixValue(ctx, [0.1, -0.2, 0.0])
    dut.lever_arm_input.FixValue(ctx, [0.248])
    fx = 5.305 * (GRAVITY * 0.02 - 0.25 * 0.1) / 0.248
    fy = 5.305 * (GRAVITY * -0.01 - 0.25 * -0.2) / 0.248
    new = dut.EvalUniquePeriodicDiscreteUpdate(ctx)
    np.testing.assert_allclose(new.get_vector(0).value(), [fx, fy])
    np.testing.assert_allclose(new.get_vector(1).value(), [fx, fy])
    ctx.SetDiscreteState(1, [0.0, 0.0])
    ctx.SetDiscreteState(2, [1.0])
    new = dut.EvalUniquePeriodicDiscreteUpdate(ctx)
    np.testing.assert_allclose(new.get_vector(1).value(), [0.1 * fx, 0.1 * fy])
    paper = ForceObserver(ForceObserverConfig(lever_arm=LeverArmConfig("com_height"),
                                              use_measured_height=False))
    f = paper.instantaneous_force([0.01, 0], [0.03, 0, 0.3], [0.1, 0, 0], 0.248)
    assert f[0] == pytest.approx(5.305 * (GRAVITY * 0.02 - 0.26 * 0.1) / 0.26)


def test_mass_estimator_whole_step_windows():
    """Baseline = the first 4-step window; later windows give (F̄ − F̄₀)/(mu g + ā),
    published once per step, clamped to the table."""
    steps = np.arange(0.0, 12.01, 0.75)  # 16 steps of 0.75 s
    dut = MassEstimator(MassEstimatorConfig(skip_steps=0), steps)
    ins, outs = _ports(dut)
    assert ins == {"force_estimate": 2, "com_acc_measured": 3}
    assert outs == {"mass_estimate": 1, "estimate_count": 1, "window_force": 2}
    sim = Simulator(dut)
    ctx = sim.get_mutable_context()
    dut.force_estimate_input.FixValue(ctx, [1.2, 0.0])  # the empty cart's drag + bias
    dut.com_acc_measured_input.FixValue(ctx, [0.0, 0.0, 0.0])
    sim.AdvanceTo(2.995)  # the samples of the first four steps
    dut.force_estimate_input.FixValue(ctx, [1.2 + 0.07 * GRAVITY * 4.0, 0.0])  # + 4 kg
    sim.AdvanceTo(3.005)  # four steps closed: the baseline is known, no estimate yet
    assert dut.estimate_count_output.Eval(ctx)[0] == 0
    assert dut.window_force_output.Eval(ctx)[0] == pytest.approx(1.2)
    sim.AdvanceTo(3.75 + 0.005)  # one loaded step in the window: a quarter
    assert dut.mass_estimate_output.Eval(ctx)[0] == pytest.approx(1.0, rel=0.02)
    sim.AdvanceTo(6.0 + 0.005)
    assert dut.mass_estimate_output.Eval(ctx)[0] == pytest.approx(4.0, rel=1e-6)
    assert dut.estimate_count_output.Eval(ctx)[0] == 4
    dut.force_estimate_input.FixValue(ctx, [1.2 + 0.07 * GRAVITY * 20.0, 0.0])
    sim.AdvanceTo(9.0 + 0.005)
    assert dut.mass_estimate_output.Eval(ctx)[0] == 8.0  # clamped to the table


def test_force_observer_kalman_tracks_a_force_step():
    """The Kalman mode on exact pendulum data: with a constant 3 N push it
    converges to 3 N (±0.05) within 1 s, and holds its state in the Context."""
    cfg = ForceObserverConfig(estimate="kalman", lever_arm=LeverArmConfig("com_height"),
                              use_measured_height=False)
    dut = ForceObserver(cfg)
    sim = Simulator(dut)
    ctx = sim.get_mutable_context()
    F, Z, M = 3.0, 0.26, 5.305
    c = np.array([0.02, 0.0, Z])
    p = c[:2] - np.array([Z * F / (M * GRAVITY), 0.0])  # static: c̈ = 0
    dut.zmp_measured_input.FixValue(ctx, p)
    dut.com_measured_input.FixValue(ctx, c)
    dut.com_acc_measured_input.FixValue(ctx, [0.0, 0.0, 0.0])
    dut.lever_arm_input.FixValue(ctx, [Z])
    sim.AdvanceTo(1.0)
    f = dut.force_estimate_output.Eval(ctx)
    assert f[0] == pytest.approx(F, abs=0.05)
    assert abs(f[1]) < 0.05
    assert dut.force_raw_output.Eval(ctx)[0] == pytest.approx(F)


def test_mass_estimator_cancels_an_acceleration_bias():
    """A constant accelerometer bias (0.12 m/s², both windows) does not bias the
    estimate: the window's ā enters against the baseline's (ā − ā₀)."""
    steps = np.arange(0.0, 9.01, 0.75)
    dut = MassEstimator(MassEstimatorConfig(skip_steps=0), steps)
    sim = Simulator(dut)
    ctx = sim.get_mutable_context()
    dut.force_estimate_input.FixValue(ctx, [1.0, 0.0])
    dut.com_acc_measured_input.FixValue(ctx, [0.12, 0.0, 0.0])
    sim.AdvanceTo(2.995)
    dut.force_estimate_input.FixValue(ctx, [1.0 + 0.07 * GRAVITY * 5.0, 0.0])
    sim.AdvanceTo(6.005)
    assert dut.mass_estimate_output.Eval(ctx)[0] == pytest.approx(5.0, rel=1e-9)
