"""The gait that adapts to the load, in full physics (multibody, realistic
sensors, the estimated mass, the default robot side): the gait adapter reads
a feasibility map, the footstep planner replans from the next footstep not yet
lifted, and the robot walks the changed plan. The maps here are written by
the test, so that a small load crosses their limits on the default floor
(mu 0.07, where every cell of the bundled map is capped and the adapter never
acts)."""

import json

import numpy as np
import pytest

from cartpush_drake.scenario import parse_scenario
from cartpush_drake.simulation import simulate

#: the events' protocol: 3 kg put on at 7.65 s, a step boundary, 4 cm steps
BASE = ("base: base/events\nduration: {duration}\nwalk: {{step_length: 0.04}}\n"
        "load: {{events: [{{time: 7.65, mass_kg: 3.0}}]}}\n"
        "adapt: {{enabled: true, map_file: '{map_file}'}}\n")


def _map(path, limits: dict[float, float]) -> str:
    """A feasibility map on the level floor of C_rr 0.07 with the step
    lengths [m] and largest loads [kg] of ``limits`` (12 kg: capped)."""
    cells = [{"c_rr": 0.07, "slope_deg": 0.0, "step_length_m": s, "max_load_kg": v,
              "capped": v >= 12.0} for s, v in limits.items()]
    path.write_text(json.dumps({"cells": cells, "settings": {"max_load_kg": 12.0}}))
    return str(path)


@pytest.fixture(scope="module")
def shortened(tmp_path_factory):
    p = _map(tmp_path_factory.mktemp("map") / "feasibility.json", {0.04: 1.0, 0.02: 12.0})
    r = simulate(parse_scenario(BASE.format(duration=14.0, map_file=p)))
    return r


def test_a_load_beyond_the_step_shortens_the_walked_steps(shortened):
    """With a map whose 4 cm steps carry 1 kg and 2 cm steps any load, the
    3 kg load is estimated, the adapter commands 2 cm (one change, no
    overload), and every footstep lifted after the command lands 2 cm ahead of
    the other foot (the walked plan's footsteps: 4 cm before, 2 cm after,
    except the last that closes the feet); the robot does not fall."""
    m, t = shortened.metrics, shortened.series["t"]
    assert not m["fell"] and m["mass_estimate_kg"] == pytest.approx(3.0, rel=0.25)
    assert [c["step_length_m"] for c in m["gait_changes"]] == [0.02]
    assert m["step_length_final_m"] == pytest.approx(0.02)
    assert m["overloaded_time_s"] is None
    cmd = np.asarray(shortened.series["gait_step_length"]).ravel()
    t_cmd = float(t[np.argmax(np.isfinite(cmd))])
    assert t_cmd == pytest.approx(m["gait_changes"][0]["time_s"])
    assert 7.65 < t_cmd < 10.5  # after the load, within four steps
    steps = shortened.plan.footsteps
    adv = [(b.t_lift, b.x - a.x) for a, b in zip(steps, steps[1:], strict=False)]
    before = [d for tl, d in adv[1:] if tl <= t_cmd]
    after = [d for tl, d in adv[:-1] if tl > t_cmd]
    assert before and after
    assert np.allclose(before, 0.04, atol=1e-9)
    assert np.allclose(after, 0.02, atol=1e-9)


def test_a_load_no_step_carries_stops_the_walk_with_the_cart(tmp_path):
    """With a map where no step length carries 1 kg, the 3 kg load stops the
    walk: ``overloaded`` is reported (a warning and ``overloaded_time_s``),
    the commanded step is 0 m, the robot steps in place without falling and
    the cart stands (it rolls under 1 cm in the last 3 s)."""
    p = _map(tmp_path / "feasibility.json", {0.04: 0.5, 0.02: 0.5})
    r = simulate(parse_scenario(BASE.format(duration=15.0, map_file=p)))
    m, t = r.metrics, r.series["t"]
    assert not m["fell"]
    assert m["step_length_final_m"] == 0.0
    assert m["overloaded_time_s"] is not None and 7.65 < m["overloaded_time_s"] < 10.5
    assert any("beyond every gait" in w for w in m["warnings"])
    cart = np.asarray(r.series["cart_x"])
    cart = cart[:, 0] if cart.ndim > 1 else cart
    late = t >= t[-1] - 3.0
    assert np.ptp(cart[late]) < 0.01
