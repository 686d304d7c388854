"""HandForceSensor in the standing scene: its outputs equal the reaction-force
functions of systems/hand_force.py."""

import numpy as np
import pytest
from helpers import PUSH_N


def test_hand_force_sensor_system(pushed):
    """HandForceSensor's outputs equal the functions' values at the same instant
    (within 1e-9 N): both read the plant's reaction forces at that time."""
    np.testing.assert_allclose(pushed["sensor"][:6], pushed["hands"].ravel(),
                               atol=1e-9)
    np.testing.assert_allclose(pushed["sensor"][6:], pushed["handle"], atol=1e-9)
    assert pushed["sensor"][0] + pushed["sensor"][3] == pytest.approx(-PUSH_N,
                                                                      rel=0.02)
