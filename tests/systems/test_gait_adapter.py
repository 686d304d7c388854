"""GaitAdapter: the step length chosen from the bundled feasibility map for the
load the controller acts on, checked against the map's cells read directly."""

import math

import numpy as np
import pytest

from cartpush_drake.feasibility import load_table
from cartpush_drake.systems.gait_adapter import GaitAdapter, GaitAdapterConfig


def _cell(c_rr, slope, step):
    for c in load_table()["cells"]:
        if (c["c_rr"], c["slope_deg"], c["step_length_m"]) == (c_rr, slope, step):
            return c
    raise KeyError((c_rr, slope, step))


def test_the_longest_step_that_carries_the_load_plus_the_margin():
    """On the carpet (mu 0.15, level, 4 cm nominal) the candidates are 4, 3
    and 2 cm with the map cells' own limits; a load is given the longest step
    whose limit is at least the load plus the 0.25 kg margin, and a load no
    step carries stops the walk (0 m, overloaded)."""
    dut = GaitAdapter(GaitAdapterConfig(enabled=True), 0.04, 0.15, 0.0)
    assert dut.uncovered is None
    assert dut.limits == [(s, _cell(0.15, 0.0, s)["max_load_kg"]) for s in (0.04, 0.03, 0.02)]
    lim = dict(dut.limits)
    assert lim[0.04] < lim[0.03] < lim[0.02]  # shorter steps carry more here
    assert dut.choose(lim[0.04] - 0.25) == (0.04, False)
    assert dut.choose(lim[0.04] - 0.2) == (0.03, False)
    assert dut.choose(lim[0.02] - 0.25) == (0.02, False)
    assert dut.choose(lim[0.02] - 0.2) == (0.0, True)


def test_updates_change_the_gait_back_and_latch_a_stop():
    """Through the system's updates: the nominal gait is no command (NaN); a
    heavier target mass shortens the step, a lighter one gives the nominal
    step back (commanded now), a load beyond every step stops the walk, and
    the stop and ``overloaded`` stay latched when the estimate falls again."""
    dut = GaitAdapter(GaitAdapterConfig(enabled=True), 0.04, 0.15, 0.0)
    lim = dict(dut.limits)
    ctx = dut.CreateDefaultContext()

    def step(mass):
        dut.mass_estimate_input.FixValue(ctx, [mass])
        ctx.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(ctx))
        return (float(dut.step_length_output.Eval(ctx)[0]),
                float(dut.overloaded_output.Eval(ctx)[0]))

    s, o = step(0.0)
    assert math.isnan(s) and o == 0.0
    assert step(lim[0.03] - 0.25) == (0.03, 0.0)
    assert step(0.0) == (0.04, 0.0)
    assert step(lim[0.02]) == (0.0, 1.0)
    assert step(1.0) == (0.0, 1.0)


def test_capped_cells_set_no_limit_and_uncovered_walks_are_left_alone():
    """On the level floor of mu 0.07 every corner cell is capped at the map's
    top load ("at least 12 kg"), so no load stops the walk; a floor above the
    map's C_rr range is not covered: no candidate, the output stays NaN."""
    top = load_table()["settings"]["max_load_kg"]
    assert _cell(0.07, 0.0, 0.03)["capped"] is True
    dut = GaitAdapter(GaitAdapterConfig(enabled=True), 0.03, 0.07, 0.0)
    assert all(math.isinf(lim) for _, lim in dut.limits)
    assert dut.choose(top + 5.0) == (0.03, False)
    rough = GaitAdapter(GaitAdapterConfig(enabled=True), 0.03, 0.6, 0.0)
    assert "above the feasibility map's C_rr range" in rough.uncovered and rough.limits == []
    ctx = rough.CreateDefaultContext()
    rough.mass_estimate_input.FixValue(ctx, [20.0])
    ctx.SetDiscreteState(rough.EvalUniquePeriodicDiscreteUpdate(ctx))
    assert np.isnan(rough.step_length_output.Eval(ctx)[0])


def test_a_negative_margin_is_a_one_line_error():
    """``adapt.margin_kg`` below 0 is refused with a message naming the key."""
    with pytest.raises(ValueError, match="adapt.margin_kg"):
        GaitAdapterConfig(enabled=True, margin_kg=-1.0).validate()


def test_on_by_default_on_a_straight_walk_and_off_in_the_paper_profile():
    """The default profile's multibody straight walk has ``gait_adapter``
    driving the planner's ``step_length`` input from the scheduler's target
    mass; the ``paper`` profile and a route have none (the planner's input
    unconnected)."""
    from cartpush_drake.diagrams import make_diagram
    from cartpush_drake.scenario import parse_scenario

    built = make_diagram(parse_scenario("duration: 2.0"))
    adapter, planner = built.stack.adapter, built.planner
    conns = built.diagram.connection_map()
    src = conns[(planner, planner.step_length_input.get_index())]
    assert src[0] is adapter and src[1] == adapter.step_length_output.get_index()
    src = conns[(adapter, adapter.mass_estimate_input.get_index())]
    assert src[0] is built.stack.scheduler
    assert src[1] == built.stack.scheduler.target_mass_output.get_index()
    for text in ("profile: paper\nduration: 2.0",
                 "duration: 2.0\nroute: {waypoints: [{forward: 0.2, left: 0.0, turn_deg: 0.0}]}"):
        other = make_diagram(parse_scenario(text))
        assert other.stack.adapter is None
        p = other.planner
        assert (p, p.step_length_input.get_index()) not in other.diagram.connection_map()
