"""The load schedule (``cartpush_drake.loads``) and the per-event metrics'
return time, checked by hand."""

import numpy as np
import pytest

from cartpush_drake.evaluation.metrics import event_return_time
from cartpush_drake.loads import LoadEvent, load_mass_at, validate_schedule


def test_load_mass_at_steps_and_ramps():
    """0 before the first event; a step applies from its time on; a ramp moves
    linearly to its mass; removals go back to 0."""
    ev = [LoadEvent(2.0, 3.0), LoadEvent(5.0, 6.0, ramp=2.0), LoadEvent(9.0, 0.0)]
    assert [load_mass_at(ev, t) for t in (0.0, 1.999, 2.0, 4.9, 5.0, 6.0, 7.0, 8.9, 9.0)] \
        == pytest.approx([0, 0, 3, 3, 3, 4.5, 6, 6, 0])
    assert load_mass_at([LoadEvent(0.0, 5.0)], 0.0) == 5.0  # the cart starts loaded


def test_schedule_validation():
    """Negative times or masses, events out of order or overlapping a ramp,
    and a drop that is not the last event or does not add mass are errors."""
    validate_schedule([LoadEvent(1.0, 2.0), LoadEvent(3.0, 4.0, drop=True)])
    for bad in ([LoadEvent(-1.0, 2.0)], [LoadEvent(2.0, -1.0)],
                [LoadEvent(3.0, 2.0), LoadEvent(1.0, 1.0)],
                [LoadEvent(1.0, 2.0, ramp=3.0), LoadEvent(2.0, 1.0)],
                [LoadEvent(1.0, 2.0, drop=True), LoadEvent(3.0, 4.0)],
                [LoadEvent(1.0, 2.0), LoadEvent(3.0, 1.0, drop=True)]):
        with pytest.raises(ValueError):
            validate_schedule(bad)


def test_event_return_time_by_hand():
    """Whole steps of 1 s, deviation −20 mm for two steps after the event at
    2 s, then within 3 mm of the no-load −3 mm: back at the end of the first
    good step (5 s), 3 s after the event; a late excursion resets it."""
    t = np.arange(0.01, 10.0, 0.01)
    steps = np.arange(0.0, 11.0, 1.0)
    d = np.full_like(t, -0.003)
    d[(t >= 2.0) & (t < 4.0)] = -0.020
    assert event_return_time(t, d, steps, 2.0, 9.99, -0.003) == pytest.approx(3.0)
    d[(t >= 7.0) & (t < 8.0)] = 0.005
    assert event_return_time(t, d, steps, 2.0, 9.99, -0.003) == pytest.approx(7.0)
    assert event_return_time(t, d, steps, 2.0, 9.99, None) is None
