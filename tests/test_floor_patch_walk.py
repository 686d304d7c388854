"""A carpet patch across the walk, in full physics (multibody, realistic
sensors, the estimated mass, the default robot side, the ideal plant): the
cart's wheels roll onto a patch of C_rr 0.15 from the default floor's 0.07
while the robot pushes; the robot is given the patch on its floor map."""

import pytest

from cartpush_drake.scenario import parse_scenario
from cartpush_drake.simulation import simulate

#: the carpet from x = 0.55 m: the front wheels reach it at about 6 s, the rear
#: ones at about 11 s (4 cm steps, 0.75 s each, after a 1.65 s stand)
SCENARIO = ("base: base/events\nduration: {duration}\nrobot: {{floor_map: {floor_map}}}\n"
            "floor: {{patches: [{{x_min: 0.55, x_max: 3.0, rolling_coefficient: 0.15, "
            "name: carpet}}]}}\nload: {{events: {events}}}\n")


@pytest.fixture(scope="module")
def mapped():
    return simulate(parse_scenario(SCENARIO.format(
        duration=16.0, floor_map="true", events="[{time: 9.1, mass_kg: 3.0}]")))


def test_the_patch_is_not_a_load_and_a_load_on_it_is_estimated(mapped):
    """With the map: the drag that grows as the wheels roll onto the carpet is
    not taken for a load (no false trigger, no change before the load), and a
    3 kg load put on at 9.1 s, mid-step, with the front wheels on the carpet
    and the rear ones not, is estimated within 5 %; the robot does not fall
    and the true centre of pressure's mean deviation from the planned ZMP over
    the last four steps is within 3 mm."""
    m = mapped.metrics
    assert not m["fell"]
    assert m["false_triggers"] == 0
    assert m["mass_estimate_kg"] == pytest.approx(3.0, rel=0.05)
    assert abs(m["zmp_offset_x_final_m"]) < 0.003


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
