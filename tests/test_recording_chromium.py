"""recording.html tells the run's story, checked in a real browser.

A short recorded multibody run (``fig8_experiment``, 4 s, the 5 kg load put on
at 3.0 s instead of 7.65 s) is opened in headless Chromium (Debian's
``chromium`` and ``chromium-driver``, which ``make setup`` installs where
missing; driven by Selenium). Through the page's JavaScript (``viewer``, the
Meshcat viewer of the StaticHtml page, its ``animator`` and its three.js scene
tree) the tests seek the animation before and after the load and check what
the page shows. When Chromium is missing the module tries the setup's
installation once; it skips (with the reason) only when that fails.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import time

import pytest

from cartpush_drake.loads import LoadEvent
from cartpush_drake.reporting.recording import PANEL_ID, load_visibility
from cartpush_drake.scenario import load_scenario
from cartpush_drake.simulation import simulate

#: The run: its length and the load's arrival [s], the load [kg].
DURATION, LOAD_TIME, LOAD_KG = 4.0, 3.0, 5.0
BEFORE, AFTER = 2.5, 3.5  # seek times on either side of the load [s]
#: The scene-tree paths (below the root) of the deck's load body, the robot, the cart.
LOAD = ["drake", "visualizer", "cart", "load"]
ROBOT = ["drake", "visualizer", "NaoH25V50"]
CART = ["drake", "visualizer", "cart"]
#: The browser's viewport (a 4:3 window, the narrowest the camera allows for).
VIEWPORT = (1024, 768)

#: Helpers defined in the page: ``node(path)`` walks the scene tree without
#: creating nodes (``scene_tree.find`` would), ``shown(object)`` is the
#: object's visibility with its ancestors'.
_HELPERS = """
window.__t = {
  node: function (path) {
    var n = viewer.scene_tree;
    for (var i = 0; i < path.length; i++) {
      n = n.children[path[i]];
      if (n === undefined) { return null; }
    }
    return n;
  },
  shown: function (o) {
    for (; o; o = o.parent) { if (!o.visible) { return false; } }
    return true;
  },
  meshes: function (o) {
    var out = [];
    o.traverse(function (x) { if (x.isMesh) { out.push(x); } });
    return out;
  },
  seek: function (t) {
    viewer.animator.seek(t);
    viewer.render();
    return window.cartpushPanel ? window.cartpushPanel.update() : null;
  }
};
"""

#: Errors of the page, kept from before its first script runs.
_CAPTURE_ERRORS = """
window.__errors = [];
window.addEventListener("error", function (e) {
  window.__errors.push(String(e.message) + " @ " + e.filename + ":" + e.lineno);
});
window.addEventListener("unhandledrejection", function (e) {
  window.__errors.push("unhandled rejection: " + String(e.reason));
});
"""


def _apt_prefix() -> list[str] | None:
    if os.geteuid() == 0:
        return []
    if shutil.which("sudo") and subprocess.run(["sudo", "-n", "true"],
                                               capture_output=True).returncode == 0:
        return ["sudo", "-n"]
    return None


def _install_chromium() -> str:
    """Installs Debian's chromium and chromium-driver as the Makefile's setup
    does; returns why it could not ('' when it ran)."""
    if shutil.which("apt-get") is None:
        return "apt-get is not available"
    prefix = _apt_prefix()
    if prefix is None:
        return "not root and no password-less sudo for apt-get"
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    install = [*prefix, "apt-get", "install", "-y", "-q", "chromium", "chromium-driver"]
    try:
        r = subprocess.run(install, capture_output=True, text=True, env=env, timeout=1800)
        if r.returncode != 0:
            subprocess.run([*prefix, "apt-get", "update", "-q"], capture_output=True,
                           env=env, timeout=900)
            r = subprocess.run(install, capture_output=True, text=True, env=env,
                               timeout=1800)
    except (OSError, subprocess.TimeoutExpired) as e:
        return f"apt-get failed: {e}"
    if r.returncode != 0:
        last = (r.stderr.strip().splitlines() or ["?"])[-1]
        return f"apt-get install chromium chromium-driver failed: {last}"
    return ""


def _chromium() -> tuple[str, str]:
    """(browser, driver) executables; installs them if missing, skips if that fails."""
    def find():
        browser = shutil.which("chromium") or shutil.which("chromium-browser")
        return browser, shutil.which("chromedriver")

    browser, driver = find()
    if browser is None or driver is None:
        why = _install_chromium()
        browser, driver = find()
        if browser is None or driver is None:
            pytest.skip(f"Chromium cannot be installed here ({why or 'not found after apt-get'}"
                        "): recording.html is not checked in a browser")
    return browser, driver


@pytest.fixture(scope="module")
def recording_file(tmp_path_factory):
    """recording.html of fig8_experiment cut to 4 s, the load put on at 3.0 s."""
    s = load_scenario("fig8_experiment")
    s.duration = DURATION
    s.load.time = LOAD_TIME
    assert s.load.mass_kg == LOAD_KG
    result = simulate(s, record=True)
    assert result.metrics["fell"] is False
    path = tmp_path_factory.mktemp("recording") / "recording.html"
    path.write_text(result.recording_html, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def page(recording_file, tmp_path_factory):
    """The recording open in headless Chromium, its scene and animation loaded
    (stable over a second), the animation paused."""
    browser, driver_path = _chromium()
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.fail("selenium is missing: install the test extra (pip install -e '.[test]')")
    options = webdriver.ChromeOptions()
    options.binary_location = browser
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
                "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                f"--window-size={VIEWPORT[0]},{VIEWPORT[1]}",
                f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(driver_path), options=options)
    try:
        driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {
            "width": VIEWPORT[0], "height": VIEWPORT[1], "deviceScaleFactor": 1,
            "mobile": False})
        driver.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument",
                               {"source": _CAPTURE_ERRORS})
        driver.set_script_timeout(30)
        driver.get(recording_file.as_uri())
        state, stable, deadline = None, 0, time.monotonic() + 90
        while stable < 4:
            assert time.monotonic() < deadline, f"the recording did not load: {state}"
            time.sleep(0.3)
            now = driver.execute_script(
                "if (!window.viewer || !viewer.animator) { return null; }"
                "var n = 0; viewer.scene.traverse(function (o) { if (o.isMesh) { n++; } });"
                "return [viewer.animator.actions.length, n];")
            stable = stable + 1 if now is not None and now[0] > 0 and now == state else 0
            state = now
        driver.execute_script(_HELPERS + "viewer.animator.pause(); viewer.set_3d_pane_size();")
        yield driver
    finally:
        driver.quit()


def _shown(page, path, t) -> bool:
    return page.execute_script(
        "__t.seek(arguments[1]); var n = __t.node(arguments[0]);"
        "return n === null ? null : __t.shown(n.object);", path, t)


def test_page_has_no_javascript_error(page):
    """The page loads its scene and animation with no JavaScript error: nothing
    reached window.onerror or unhandledrejection, no SEVERE console entry."""
    errors = page.execute_script("return window.__errors;")
    severe = [e for e in page.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == [] and severe == [], (errors, severe)
    assert page.execute_script("return viewer.animator.actions.length;") > 50


def test_load_box_hidden_before_the_load_and_shown_after(page):
    """The deck's load box (a mesh under /drake/visualizer/cart/load) is not
    visible before the load's 3.0 s and is visible after it; the robot and the
    cart stay visible at both times."""
    meshes = page.execute_script("return __t.meshes(__t.node(arguments[0]).object).length;",
                                 LOAD)
    assert meshes >= 1
    assert _shown(page, LOAD, BEFORE) is False
    assert _shown(page, ROBOT, BEFORE) is True and _shown(page, CART, BEFORE) is True
    assert _shown(page, LOAD, AFTER) is True
    assert _shown(page, LOAD, 0.0) is False and _shown(page, LOAD, DURATION - 0.01) is True


def test_panel_shows_time_and_the_load_after_it_arrives(page):
    """The text panel follows the animation's clock: before the load it shows
    the time and an empty cart, after it the 5 kg load; the estimate and the
    scheduled mass have their rows; the load schedule is listed."""
    before = page.execute_script("return __t.seek(arguments[0]);", BEFORE)
    after = page.execute_script("return __t.seek(arguments[0]);", AFTER)
    shown = page.execute_script(
        "return document.getElementById(arguments[0]).textContent;", PANEL_ID)
    assert shown == after
    assert "t = 2.50 s" in before and "load on the cart  0.00 kg" in before
    assert "t = 3.50 s" in after and "load on the cart  5.00 kg" in after
    for row in ("estimate", "scheduled (gains)", "load events: 5.0 kg at 3.00 s"):
        assert row in after, row


def test_animation_loops_in_step_and_controls_start_open(page):
    """The animation repeats (three.js LoopRepeat, many repetitions), every
    animated track lasts the whole run (so the tracks stay in step over the
    loops): running the mixer past the end wraps all of them to the same
    time near the start, where the load box is hidden again; the controls
    (the GUI with the animation's play/pause/time) start open."""
    info = page.execute_script("""
        var a = viewer.animator;
        var d = a.actions.map(function (x) { return x._clip.duration; })
                         .filter(function (x) { return x > 0; });
        return {loop: a.actions[0].loop, repetitions: a.actions[0].repetitions,
                durations: d, duration: a.duration, gui_closed: viewer.gui.closed};""")
    assert info["loop"] == 2201 and info["repetitions"] > 1000  # THREE.LoopRepeat
    assert info["duration"] == pytest.approx(DURATION, abs=0.04)
    assert min(info["durations"]) == pytest.approx(max(info["durations"]), abs=1e-9)
    assert info["gui_closed"] is False
    times = page.execute_script("""
        var a = viewer.animator; a.seek(arguments[0]); a.mixer.update(0.3);
        return a.actions.filter(function (x) { return x._clip.duration > 0; })
                        .map(function (x) { return x.time; });""", DURATION - 0.1)
    assert min(times) == pytest.approx(max(times), abs=1e-6)
    assert min(times) == pytest.approx(0.2, abs=0.05)
    assert page.execute_script(
        "viewer.render(); return __t.shown(__t.node(arguments[0]).object);", LOAD) is False


def test_camera_frames_robot_and_cart(page):
    """At the start and at the end of the run every mesh of the robot and of
    the cart (the load box too, once on) projects inside the 4:3 view, and
    the robot fills at least a quarter of its height."""
    for t in (0.0, DURATION - 0.01):
        box = page.execute_script("""
            __t.seek(arguments[0]);
            var cam = viewer.camera; cam.updateMatrixWorld(); viewer.scene.updateMatrixWorld(true);
            var out = {};
            [["robot", arguments[1]], ["cart", arguments[2]]].forEach(function (item) {
              var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
              __t.meshes(__t.node(item[1]).object).forEach(function (m) {
                if (!__t.shown(m)) { return; }
                m.geometry.computeBoundingBox();
                var b = m.geometry.boundingBox, V = m.position.constructor;
                for (var k = 0; k < 8; k++) {
                  var p = new V(k & 1 ? b.max.x : b.min.x, k & 2 ? b.max.y : b.min.y,
                                k & 4 ? b.max.z : b.min.z);
                  p.applyMatrix4(m.matrixWorld).project(cam);
                  [p.x, p.y, p.z].forEach(function (v, i) {
                    lo[i] = Math.min(lo[i], v); hi[i] = Math.max(hi[i], v); });
                }
              });
              out[item[0]] = [lo, hi];
            });
            out.aspect = cam.aspect;
            return out;""", t, ROBOT, CART)
        assert box["aspect"] == pytest.approx(VIEWPORT[0] / VIEWPORT[1], rel=1e-3)
        for name in ("robot", "cart"):
            lo, hi = box[name]
            assert all(-1.0 <= v for v in lo) and all(v <= 1.0 for v in hi), (t, name, box)
        assert box["robot"][1][1] - box["robot"][0][1] > 0.5, (t, box)


def test_load_visibility_follows_the_schedule():
    """load_visibility (no browser): the deck's box shows while a load is on
    (several events, a removal, a ramp, a loaded start, the cart's own
    initial load) and a dropped box from its drop on."""
    on, off = True, False
    two = [LoadEvent(7.65, 3.0), LoadEvent(15.3, 6.0)]
    assert load_visibility(two) == ([(0.0, off), (7.65, on)], [])
    removed = [LoadEvent(7.65, 5.0), LoadEvent(15.3, 0.0)]
    assert load_visibility(removed)[0] == [(0.0, off), (7.65, on), (15.3, off)]
    ramp = [LoadEvent(2.0, 4.0, ramp=1.0), LoadEvent(6.0, 0.0, ramp=2.0)]
    assert load_visibility(ramp)[0] == [(0.0, off), (2.0, on), (8.0, off)]
    assert load_visibility([LoadEvent(0.0, 5.0)])[0] == [(0.0, on)]
    assert load_visibility(removed, base_kg=1.0)[0] == [(0.0, on)]
    drop = [LoadEvent(7.65, 5.0, drop=True)]
    assert load_visibility(drop) == ([(0.0, off)], [(0.0, off), (7.65, on)])
    assert load_visibility([LoadEvent(3.0, 2.0), LoadEvent(7.0, 5.0, drop=True)]) == (
        [(0.0, off), (3.0, on)], [(0.0, off), (7.0, on)])
