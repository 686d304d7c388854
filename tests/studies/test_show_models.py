"""`run_show_models`: offline Meshcat recording and metrics of NAO holding the cart."""

from __future__ import annotations

import base64
import json
import re

import pytest

from cartpush_drake.studies.show_models import show_models as run_show_models


@pytest.fixture(scope="module")
def show_out(tmp_path_factory):
    """One 1 s run of show-models into a temp folder."""
    out = tmp_path_factory.mktemp("show_models")
    metrics = run_show_models(out, duration=1.0)
    return out, metrics


def _scene_paths(html: str) -> set[str]:
    """Meshcat object paths in the msgpack ``data:`` blobs of a StaticHtml page."""
    paths = set()
    for blob in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)",
                           html):
        for m in re.finditer(rb"/drake/visualizer/[A-Za-z0-9_/.:-]+",
                             base64.b64decode(blob)):
            paths.add(m.group(0).decode())
    return paths


def test_html_is_self_contained(show_out):
    """recording.html exists, > 2 MB (meshcat.js inlined), no external src/href."""
    out, _ = show_out
    html = (out / "recording.html").read_text(encoding="utf-8")
    assert len(html) > 2_000_000
    assert not re.search(r"<script[^>]*\bsrc\s*=\s*[\"']?https?:", html, re.I)
    assert not re.search(r"<link[^>]*\bhref\s*=\s*[\"']?https?:", html, re.I)
    assert not list(out.glob("*.tmp")) and not list(out.glob(".*.tmp"))


def test_html_contains_robot_and_cart(show_out):
    """The recording holds NAO's torso/feet and the cart's chassis/wheels/handle."""
    out, _ = show_out
    paths = _scene_paths((out / "recording.html").read_text(encoding="utf-8"))
    for p in ("/drake/visualizer/NaoH25V50/torso",
              "/drake/visualizer/NaoH25V50/l_ankle",
              "/drake/visualizer/NaoH25V50/r_wrist",
              "/drake/visualizer/cart/chassis",
              "/drake/visualizer/cart/wheel_front_left",
              "/drake/visualizer/cart/handle",
              "/drake/visualizer/cart/load"):
        assert p in paths, p
    assert len(paths) > 60


def test_metrics(show_out):
    """metrics.json: the robot stands, FSRs carry its 52.05 N, no push at the hands."""
    out, metrics = show_out
    on_disk = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    assert on_disk == metrics
    assert metrics["sim_time_s"] == 1.0
    assert metrics["fell"] is False
    assert metrics["weight_N"] == pytest.approx(52.05, abs=0.01)
    assert metrics["fsr_sum_N"] == pytest.approx(metrics["weight_N"], rel=0.02)
    assert abs(metrics["hand_force_x_N"]) < 0.05
    assert metrics["realtime_factor"] > 0.3
