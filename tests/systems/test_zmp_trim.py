"""ZmpTrim: the step-to-step integral on the measured ZMP per support foot,
checked against hand-computed updates on a fixed plan with the measured
deviation given (open loop)."""

import numpy as np
import pytest
from helpers import ports
from pydrake.systems.analysis import Simulator

from cartpush_drake.gait import FootstepPlan, WalkConfig
from cartpush_drake.systems.zmp_trim import ZmpTrim, ZmpTrimConfig

T = 0.01
#: the straight walk's steps start at 1.65 + 0.75 k s
PLAN = FootstepPlan(WalkConfig(), 20.0)
#: the settings of these tests (a round gain, one settling step, a 6 mm clamp)
SETTINGS = ZmpTrimConfig(enabled=True, gain=0.5, max_trim_m=0.006, settle_steps=1)


def _side(t: float) -> int:
    """0 while the left foot supports the step containing ``t``, else 1."""
    b = PLAN.step_boundaries()
    k = int(np.searchsorted(b, t + 1e-9, side="right")) - 1
    a, c = b[k], b[k + 1]
    return 0 if PLAN.support_phase(a + 0.25 * (c - a))[0] == "L" else 1


def _run(deviation, mass, t_end: float, config: ZmpTrimConfig | None = None):
    """Runs the trim alone to ``t_end`` with the measured ZMP ``deviation(t)`` [m]
    ahead of a planned ZMP at the origin and the scheduled ``mass(t)`` [kg];
    returns the system, its context and the side_trim output per tick."""
    dut = ZmpTrim(config or SETTINGS, T)
    sim = Simulator(dut)
    ctx = sim.get_mutable_context()
    dut.plan_input.FixValue(ctx, PLAN)
    dut.zmp_plan_input.FixValue(ctx, [0.0, 0.0])
    out = []
    for k in range(int(round(t_end / T)) + 1):
        t = k * T
        dut.zmp_measured_input.FixValue(ctx, [deviation(t), 0.0])
        dut.scheduled_mass_input.FixValue(ctx, [mass(t)])
        sim.AdvanceTo(t + 0.5 * T)
        out.append(dut.side_trim_output.Eval(ctx).copy())
    return dut, ctx, np.array(out)


def test_ports():
    """Four inputs (the plan abstract) and the two-foot trim."""
    ins, outs = ports(ZmpTrim(ZmpTrimConfig(enabled=True), T))
    assert ins == {"zmp_measured": 2, "zmp_plan": 2, "scheduled_mass": 1, "plan": 0}
    assert outs == {"side_trim": 2}


def test_one_update_against_hand_computed_values():
    """Baselines −4 mm (left) and −5 mm (right) before the load; 5 kg scheduled
    from 8.0 s, steady; from 8.4 s the measured deviation is 3 mm behind the
    baseline on the left and 1 mm ahead on the right. The first step learnt
    from is the second whole steady step (settle_steps 1): at its end
    g_L = −0.5 (−3 mm)/5 kg = 3e-4 m/kg, and after the right foot's
    g_R = −0.5 (+1 mm)/5 kg = −1e-4 m/kg, each used two steps later (at
    the ends of the 10.65-11.4 and 11.4-12.15 s steps); the output is g m
    low-passed."""
    base = (-0.004, -0.005)
    err = (-0.003, 0.001)

    def deviation(t):
        j = _side(t)
        return base[j] + (err[j] if t >= 8.4 else 0.0)

    dut, ctx, out = _run(deviation, lambda t: 5.0 if t >= 8.0 else 0.0, 12.89)
    np.testing.assert_allclose(dut.baselines(ctx), base, atol=1e-12)
    # steps from 1.65 + 0.75k: 8.4-9.15 is the first whole steady step (not learnt),
    # 9.15-9.9 the first learnt, 9.9-10.65 the second
    b = PLAN.step_boundaries()
    assert b[9] == pytest.approx(8.4) and b[11] == pytest.approx(9.9)
    j1, j2 = _side(9.2), _side(9.95)
    assert {j1, j2} == {0, 1}
    g = np.zeros(2)
    g[j1] = -0.5 * err[j1] / 5.0
    g[j2] = -0.5 * err[j2] / 5.0
    np.testing.assert_allclose(dut.trim_per_kg(ctx), g, atol=1e-12)
    # the output settles on g m (time constant 0.25 s; 0.74 s after the last update)
    np.testing.assert_allclose(out[-1], 5.0 * g, atol=0.06 * 5.0 * np.abs(g).max())


def test_no_disturbance_no_trim():
    """With the load scheduled and the measured deviation on its no-load
    baseline every step, the trim stays exactly 0 (it changes nothing)."""
    _, ctx, out = _run(lambda t: (-0.004, -0.005)[_side(t)],
                       lambda t: 5.0 if t >= 8.0 else 0.0, 14.0)
    assert np.abs(out).max() < 1e-15


def test_clamped_and_scaled_by_the_scheduled_load():
    """An error that does not go away (open loop) drives the trim to its
    clamp, 6 mm; halving the scheduled load halves the trim (a removal
    takes it away with the scheduler's blend)."""
    def deviation(t):
        return -0.004 + (-0.004 if t >= 8.4 else 0.0)

    _, _, out = _run(deviation, lambda t: 4.0 if 8.0 <= t < 17.0 else 2.0 if t >= 17.0
                     else 0.0, 17.9)
    np.testing.assert_allclose(out[int(round(16.99 / T))], [0.006, 0.006], rtol=0.02)
    # before the 2 kg load is learnt from (its first step is used at 19.65 s)
    np.testing.assert_allclose(out[int(round(17.89 / T))], [0.003, 0.003], rtol=0.05)


def test_a_loaded_step_found_late_never_joins_the_baseline():
    """The load is on from 7.9 s but scheduled only from 9.2 s (found late):
    the two whole steps between were loaded with no load scheduled, and the
    baseline (used 2 steps later, dropped at the new level) keeps its no-load
    value."""
    def deviation(t):
        return -0.004 + (-0.015 if t >= 7.9 else 0.0)

    dut, ctx, _ = _run(deviation, lambda t: 5.0 if t >= 9.2 else 0.0, 9.5)
    np.testing.assert_allclose(dut.baselines(ctx), [-0.004, -0.004], atol=1e-12)


def test_config_errors_are_one_line():
    """Out-of-range settings raise a one-line ValueError naming the key."""
    for kw, key in (({"gain": 0.0}, "trim.gain"), ({"min_mass_kg": 0.0}, "trim.min_mass_kg"),
                    ({"delay_steps": 9}, "trim.delay_steps"),
                    ({"max_trim_m": -1.0}, "trim.max_trim_m")):
        with pytest.raises(ValueError, match=key):
            ZmpTrimConfig(**kw).validate()


def test_a_second_load_found_late_is_not_learnt():
    """3 kg steady from 8.0 s; the deviation is on its baseline until a second
    load comes at 12.3 s (−10 mm) that is scheduled only at 13.6 s (found
    late, after a whole step at the old level): the step that carried it
    with 3 kg scheduled is dropped with the change, so nothing is learnt and
    the trim stays 0 (the undetected step is no model error)."""
    def deviation(t):
        return -0.004 + (-0.010 if t >= 12.3 else 0.0)

    _, ctx, out = _run(deviation, lambda t: 6.0 if t >= 13.6 else 3.0 if t >= 8.0 else 0.0,
                       13.9)
    assert np.abs(out).max() < 1e-15


def test_scenario_errors_are_one_line():
    """A scenario with the trim on the reduced model, or a bad gain, is a
    one-line ScenarioError; the paper profile has the trim off, the default on."""
    from cartpush_drake.scenario import Scenario, ScenarioError, parse_scenario

    with pytest.raises(ScenarioError, match="trim.enabled needs model: multibody"):
        parse_scenario("profile: paper\nmodel: reduced\ntrim: {enabled: true}")
    with pytest.raises(ScenarioError, match=r"trim.gain must be in \(0, 1\]"):
        parse_scenario("trim: {gain: 2.0}")
    assert Scenario.for_profile("default").trim.enabled
    assert not Scenario.for_profile("paper").trim.enabled
