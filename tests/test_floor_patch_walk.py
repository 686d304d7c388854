"""A carpet patch across the walk, in full physics (multibody, realistic
sensors, the estimated mass, the default robot side, the ideal plant): the
cart's wheels roll onto a patch of C_rr 0.15 from the default floor's 0.07
while the robot pushes; the robot is given the patch on its floor map."""

import numpy as np
import pytest

from cartpush_drake.diagrams.control_stack import floor_belief
from cartpush_drake.scenario import parse_scenario, resolve_robot
from cartpush_drake.simulation import simulate

#: the carpet from x = 0.55 m: the front wheels reach it at about 6 s, the rear
#: ones at about 11 s (4 cm steps, 0.75 s each, after a 1.65 s stand)
SCENARIO = ("base: base/events\nduration: {duration}\nrobot: {{floor_map: {floor_map}}}\n"
            "floor: {{patches: [{{x_min: 0.55, x_max: 3.0, rolling_coefficient: 0.15, "
            "name: carpet}}]}}\nload: {{events: {events}}}\n")


def _wheel_probes(builder, measured, stack):
    rr = builder.GetSubsystemByName("rolling_resistance")
    return {"wheel_c_rr": rr.GetOutputPort("wheel_c_rr"),
            "wheel_n": rr.GetOutputPort("wheel_normal_forces")}


@pytest.fixture(scope="module")
def mapped():
    return simulate(parse_scenario(SCENARIO.format(
        duration=16.0, floor_map="true", events="[{time: 9.1, mass_kg: 3.0}]")),
        probes=_wheel_probes)


def test_the_believed_coefficient_is_the_plants_drag_over_weight(mapped):
    """The robot's belief under the planned cart (the axles' coefficients
    weighted by the push's pitch moment) against the plant's own
    sum(C_rr,k N_k) / sum(N_k) of the four wheels' contact forces, each
    averaged over a whole step (the estimator's window): within 0.002 (2.5 %
    of the patch's step of 0.08) on every step whose wheels are 3 cm or
    more from the patch's edge (at the planned and the true cart position),
    with the front wheels alone on the carpet
    (where the plain mean of the four would be off by about 0.01) and with
    all four on it."""
    s = mapped.series
    t = s["t"]
    c, n = np.asarray(s["wheel_c_rr"]), np.asarray(s["wheel_n"])
    if c.shape[0] != len(t):
        c, n = c.T, n.T
    plant = (c * n).sum(axis=1) / n.sum(axis=1)
    sc = resolve_robot(mapped.scenario)
    from cartpush_drake.diagrams.multibody import route_cart_offset
    belief = floor_belief(sc, route_cart_offset(sc))
    poses = belief.cart_poses(mapped.plan, t)
    believed = np.array([belief.at(*p) for p in poses])
    # the wheels 3 cm or more from the edge at both the planned and the true
    # cart position (the cart runs up to about 3 cm ahead of the plan)
    x = np.minimum(poses[:, 0], s["cart_x"])
    x_max = np.maximum(poses[:, 0], s["cart_x"])
    front_only = (x + 0.12 > 0.58) & (x_max - 0.12 < 0.52) & (t > 2.0)
    all_on = (x - 0.12 > 0.58) & (t > 2.0)
    b = mapped.plan.step_boundaries()
    checked = {"front": 0, "all": 0}
    for t0, t1 in zip(b, b[1:], strict=False):
        step = (t >= t0) & (t < t1)
        for name, sel in (("front", front_only), ("all", all_on)):
            if step.any() and np.all(sel[step]):  # whole steps: the estimator's windows
                checked[name] += 1
                assert abs(believed[step].mean() - plant[step].mean()) < 0.002
                if name == "front":  # more than the plain mean of the four (0.11)
                    assert plant[step].mean() > 0.11 + 0.005
    assert checked["front"] >= 3 and checked["all"] >= 3


def test_the_patch_is_not_a_load_and_a_load_on_it_is_estimated(mapped):
    """With the map: the drag that grows as the wheels roll onto the carpet is
    not taken for a load (no false trigger, no change before the load), and a
    3 kg load put on at 9.1 s, mid-step, with the front wheels on the carpet
    and the rear ones not, is estimated within 5 %; the robot does not fall
    and the true centre of pressure is back within 3 mm of its value before
    the load (the mean deviation from the planned ZMP over the last four
    steps against that over the four steps before the load, the front wheels
    on the carpet in both)."""
    m = mapped.metrics
    assert not m["fell"]
    assert m["false_triggers"] == 0
    assert m["mass_estimate_kg"] == pytest.approx(3.0, rel=0.05)
    assert abs(m["zmp_offset_x_final_m"] - m["zmp_offset_x_before_m"]) < 0.003


def test_without_the_map_the_patch_reads_as_a_load():
    """The same walk, empty, with the robot believing mu 0.07 everywhere
    (``robot.floor_map: false``): the rise of the drag on the carpet is taken
    for a load (a false trigger before 9 s), so the test above exercises the
    map."""
    r = simulate(parse_scenario(SCENARIO.format(duration=9.0, floor_map="false",
                                                events="[]")))
    assert not r.metrics["fell"]
    assert r.metrics["false_triggers"] >= 1
    assert r.metrics["mass_estimate_kg"] > 0.6
