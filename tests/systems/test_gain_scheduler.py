"""GainScheduler and SchedulerConfig: the time and automatic triggers, the
ramp, the ablation flags and the configuration checks."""

import math

import pytest
from helpers import ports
from pydrake.systems.analysis import Simulator

from cartpush_drake.preview import GainTable, PreviewConfig
from cartpush_drake.systems.gain_scheduler import GainScheduler, SchedulerConfig

CONFIG = PreviewConfig()
TABLE = GainTable(CONFIG)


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
    ins, outs = ports(dut)
    assert ins == {"mass_estimate": 1, "estimate_count": 1}
    assert outs == {"gains": 0, "scheduled_mass": 1, "zmp_offset": 2, "trigger_time": 1,
                    "target_mass": 1, "ramping": 1}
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
