"""FsrTare: the in-air tare learns each FSR's offset and removes it.

The unit tests drive the tare with synthetic readings (a ZOH trajectory at
10 ms: each foot reads its bias plus noise in the air and 12 N per sensor in
stance, following the plan's swings); the multibody test walks the NAO with a
+1 N bias on one FSR and checks that the tare wired in by
``sensors.tare.enabled`` finds it.
"""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from cartpush_drake.gait import FootstepPlan, WalkConfig
from cartpush_drake.systems.fsr_tare import FsrTare, FsrTareConfig

T = 0.01
BIAS = np.array([1.0, 0.0, -0.5, 0.0, 0.3, 0.0, 0.0, 0.2])  # [N]
STANCE = 12.0  # [N] per sensor of a loaded foot
DURATION = 6.0  # [s]


def _readings(plan: FootstepPlan, ramp_ticks: int = 1, seed: int = 1):
    """Times and 8 readings per tick: bias + 0.3 N noise, plus STANCE on a foot
    on the ground, ramped linearly over ``ramp_ticks`` ticks after touch-down
    and before lift-off."""
    t = np.arange(0.0, DURATION + T / 2, T)
    rng = np.random.default_rng(seed)
    f = BIAS + 0.3 * rng.standard_normal((len(t), 8))
    r = ramp_ticks * T
    for j, side in enumerate("LR"):
        load = np.ones(len(t))
        for fs in plan.footsteps:
            if fs.side == side:
                outside = np.maximum(fs.t_lift - t, t - fs.t_land)  # < 0 in the swing
                load = np.minimum(load, np.clip(outside / r, 0.0, 1.0))
        f[:, 4 * j:4 * j + 4] += STANCE * load[:, None]
    return t, f


def _run(config: FsrTareConfig, plan, t, f):
    builder = DiagramBuilder()
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(t, f.T)))
    tare = builder.AddSystem(FsrTare(config))
    builder.Connect(src.get_output_port(), tare.fsr_forces_input)
    planner = builder.AddSystem(ConstantValueSource(AbstractValue.Make(plan)))
    builder.Connect(planner.get_output_port(), tare.plan_input)
    log_off = LogVectorOutput(tare.offsets_output, builder, T)
    log_out = LogVectorOutput(tare.fsr_forces_tared_output, builder, T)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(DURATION - T)
    ctx = sim.get_context()
    return log_off.FindLog(ctx), log_out.FindLog(ctx)


@pytest.fixture(scope="module")
def plan():
    return FootstepPlan(WalkConfig(), DURATION)


@pytest.mark.parametrize("source", ["plan", "load"])
def test_tare_learns_the_bias(plan, source):
    """After 6 s of walking (5 swings) each sensor's offset equals its bias
    within 0.1 N (0.3 N noise averaged over ≥ 70 in-air samples: σ ≈ 0.035 N), and a
    loaded sensor then reads its load: the stance mean of the tared reading
    is 12 N within 0.05 N — the +1 N biased sensor included."""
    t, f = _readings(plan)
    off, out = _run(FsrTareConfig(enabled=True, source=source), plan, t, f)
    final = off.data()[:, -1]
    assert np.max(np.abs(final - BIAS)) < 0.1
    # the last second: the left foot (sensors 0-3) in stance ticks
    ts = out.sample_times()
    w = (ts > DURATION - 1.5) & (out.data()[0] > 6.0)
    assert w.sum() > 20
    assert np.mean(out.data()[0, w]) == pytest.approx(STANCE, abs=0.05)


def test_tare_is_zero_before_a_swing(plan):
    """Before the first swing (and for fewer than min_samples in-air ticks)
    nothing is subtracted: the output equals the input."""
    t, f = _readings(plan)
    off, out = _run(FsrTareConfig(enabled=True), plan, t, f)
    ts = off.sample_times()
    early = ts < plan.footsteps[0].t_lift
    assert early.sum() > 100
    assert np.all(off.data()[:, early] == 0.0)


def test_load_source_leaves_transitions_out(plan):
    """With slow 50 ms load ramps at lift-off and touch-down and a 20 N
    threshold (so partly loaded ramp samples count as "in the air" on their
    own), the guard (3 ticks before and after below the threshold) keeps the
    ramps out: the offsets stay within 0.1 N of the bias; without the guard the
    ramp samples get in and some offset reads more than 0.15 N high."""
    t, f = _readings(plan, ramp_ticks=5)
    guarded, _ = _run(FsrTareConfig(enabled=True, source="load", guard=3,
                                    load_threshold=20.0), plan, t, f)
    assert np.max(np.abs(guarded.data()[:, -1] - BIAS)) < 0.1
    bare, _ = _run(FsrTareConfig(enabled=True, source="load", guard=0,
                                 load_threshold=20.0), plan, t, f)
    assert np.max(bare.data()[:, -1] - BIAS) > 0.15


def test_config_validation(plan):
    """A bad source or margin is refused; the plan source needs the ``plan``
    input (unconnected: the first update says so), the load source does not;
    the swing intervals are the plan's, 20 % left out at both ends."""
    with pytest.raises(ValueError):
        FsrTare(FsrTareConfig(source="median"))
    with pytest.raises(ValueError):
        FsrTare(FsrTareConfig(swing_margin=0.5))
    tare = FsrTare(FsrTareConfig(source="plan"))
    ctx = tare.CreateDefaultContext()
    tare.fsr_forces_input.FixValue(ctx, np.zeros(8))
    with pytest.raises(RuntimeError, match="plan.*is not connected"):
        tare.EvalUniquePeriodicDiscreteUpdate(ctx)
    load = FsrTare(FsrTareConfig(source="load"))
    ctx = load.CreateDefaultContext()
    load.fsr_forces_input.FixValue(ctx, np.zeros(8))
    load.EvalUniquePeriodicDiscreteUpdate(ctx)  # no plan needed
    ctx = tare.CreateDefaultContext()
    tare.plan_input.FixValue(ctx, plan)
    first = plan.footsteps[0]  # the left foot: 1.65 s to 2.25 s
    assert (first.side, first.t_lift, first.t_land) == ("L", 1.65, 2.25)
    assert tare.in_air_by_plan(ctx, 1.65 + 0.12 + 1e-9) == (True, False)
    assert tare.in_air_by_plan(ctx, 1.65 + 0.12 - 1e-9) == (False, False)
    assert tare.in_air_by_plan(ctx, 2.25 - 0.12 + 1e-9) == (False, False)


def test_tare_in_the_multibody_walk():
    """A 4.5 s multibody walk with a +1 N bias on LFsrFL and 0.3 N noise: the
    tare wired in by the scenario's ``sensors.tare`` learns 1.0 ± 0.1 N for that
    sensor and |offset| < 0.1 N for the others, and KinematicCom reads the tared
    forces (its FSR input is the tare's output)."""
    from pydrake.systems.analysis import Simulator

    from cartpush_drake.diagrams.multibody import make_multibody_diagram
    from cartpush_drake.scenario import parse_scenario
    from cartpush_drake.simulation import initialize_multibody

    s = parse_scenario("""
profile: paper
duration: 4.5
walk: {step_length: 0.02, zmp_forward_offset: 0.03}
multibody: {shoulder_pitch: 1.2}
sensors:
  preset: ideal
  fsr: {noise_std: 0.3, bias: [1.0, 0, 0, 0, 0, 0, 0, 0]}
  tare: {enabled: true}
""")
    built = make_multibody_diagram(s)
    diagram = built.diagram
    tare = diagram.GetSubsystemByName("fsr_tare")
    kcom = built.parts["kinematic_com"]
    src = diagram.connection_map()[(kcom, kcom.fsr_forces_input.get_index())]
    assert src[0] is tare
    simulator = Simulator(diagram)
    initialize_multibody(built, simulator.get_mutable_context())
    status = simulator.AdvanceTo(s.duration)
    assert status.reason() == status.ReturnReason.kReachedBoundaryTime  # no fall
    off = tare.offsets_output.Eval(tare.GetMyContextFromRoot(simulator.get_context()))
    assert off[0] == pytest.approx(1.0, abs=0.1)
    assert np.max(np.abs(off[1:])) < 0.1


def test_in_air_by_bisection_equals_the_interval_test():
    """``in_air_by_plan`` (the swing found by bisection) equals the direct
    test ``any(t_lift' <= t <= t_land')`` over the plan's swings (margins
    applied) at every 1 ms of a 6 s walk, swing ends included."""
    plan = FootstepPlan(WalkConfig(), DURATION)
    tare = FsrTare(FsrTareConfig(enabled=True))
    context = tare.CreateDefaultContext()
    tare.plan_input.FixValue(context, AbstractValue.Make(plan))
    intervals = tare.intervals(plan)
    ends = np.concatenate([intervals[s].ravel() for s in "LR"])
    n_air = 0
    for t in np.concatenate([np.arange(0.0, DURATION, 0.001), ends]):
        want = tuple(bool(np.any((intervals[s][:, 0] <= t) & (t <= intervals[s][:, 1])))
                     for s in "LR")
        assert tare.in_air_by_plan(context, float(t)) == want
        n_air += want[0] + want[1]
    assert n_air > 1000  # the walk has swings
