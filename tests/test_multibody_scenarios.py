"""Multibody scenario files through the CLI: metrics, plots and the recording."""

import base64
import json
import re

import pytest

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.cli import main
from cartpush_drake.metrics import METRIC_KEYS


@pytest.fixture(scope="module")
def short_walk(tmp_path_factory):
    """fig8_experiment cut to 4.5 s (no load yet), with its recording."""
    out = tmp_path_factory.mktemp("mb") / "fig8_short"
    rc = main(["simulate", str(DIAGRAMS_DIR / "fig8_experiment.yaml"), "--out", str(out),
               "--duration", "4.5"])
    assert rc == 0
    return out


def test_multibody_metrics_keys_and_values(short_walk):
    """metrics.json has every public key plus hand_height_m and the hand-height
    prediction; the robot walks upright; RTF is reported."""
    m = json.loads((short_walk / "metrics.json").read_text())
    assert set(METRIC_KEYS) <= set(m)
    assert m["model"] == "multibody" and m["fell"] is False and m["fall_time_s"] is None
    assert 0.22 < m["hand_height_m"] < 0.27
    assert m["predicted_zmp_offset_x_hand_m"] == pytest.approx(
        -0.07 * 5 * m["hand_height_m"] / 5.305)
    assert m["realtime_factor"] > 0.3
    # walking with the empty cart: the mean local ZMP deviation is a few mm
    assert abs(m["zmp_offset_x_final_m"]) < 0.01 and abs(m["zmp_offset_y_final_m"]) < 0.005
    assert m["force_true_x_N"] == pytest.approx(0.07 * 1.415 * 9.81, rel=0.35)


def test_recording_is_self_contained_with_overlays(short_walk):
    """recording.html opens offline (no external script or stylesheet) and
    holds the robot, the cart and the ZMP marker, trace and support polygon."""
    html = (short_walk / "recording.html").read_text()
    assert len(html) > 1_000_000
    assert not re.search(r"<script[^>]+src=[\"']https?:", html)
    assert not re.search(r"<link[^>]+href=[\"']https?:", html)
    # the scene travels as base64 msgpack data: URIs
    blobs = b"".join(base64.b64decode(b) for b in
                     re.findall(r"base64,([A-Za-z0-9+/=]+)", html))
    for needle in (b"zmp_marker", b"zmp_trace", b"support", b"cart", b"torso"):
        assert needle in blobs, needle
    for png in ("zmp_global.png", "zmp_local_x.png", "estimates.png"):
        assert (short_walk / png).stat().st_size > 10_000


def test_shove_scenario_reports_a_clean_fall(tmp_path):
    """fall_shove.yaml: the 40 N shove makes the robot fall; the run ends with
    fell: true, its time, and all outputs written (no exception)."""
    out = tmp_path / "shove"
    assert main(["simulate", str(DIAGRAMS_DIR / "fall_shove.yaml"), "--out", str(out),
                 "--no-recording"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["fell"] is True
    assert 4.0 < m["fall_time_s"] < 6.0
    assert m["sim_time_s"] == pytest.approx(m["fall_time_s"])
    assert (out / "zmp_local_x.png").exists() and not (out / "recording.html").exists()
