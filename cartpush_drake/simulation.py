"""One runner for both plants: :func:`simulate` a scenario into a :class:`RunResult`.

The diagram logs every signal with Drake's ``LogVectorOutput`` at the control
period; the load and the shove are events between ``AdvanceTo`` segments; a
fall ends the simulation through the :class:`WalkMonitor`'s termination event.
Nothing evaluates ports in a Python loop.

Series (``RunResult.series``; numpy arrays, one column per control tick
``t = k T``, k = 1..K; world frame, SI units; the same names for both
models where both have the signal):

* ``t`` (K,) [s];
* ``zmp_measured`` (2, K) the measured ZMP (reduced: the plant's noisy one;
  multibody: the FSR ZMP) [m]; ``zmp_true`` (2, K) the true ZMP (reduced);
* ``zmp_ref`` (2, K) the reference incl. the scheduler's offset, ``zmp_plan``
  (2, K) the preview model's ZMP [m]; ``com_plan`` (6, K) [x, ẋ, ẍ, y, ẏ, ÿ];
* ``support`` (2, K) the plan's support point; multibody also
  ``support_measured`` (2, K), the plan's foot weights on the measured soles [m];
* ``deviation`` (2, K) the ZMP deviation the metrics judge (on a route's
  plan in the walk's frame, x along the plan's heading and y across it, like
  ``deviation_robot_view``, ``local_zmp_x`` and ``local_ref_x``; reduced:
  zmp_true − zmp_ref; multibody: (CoP_true − S_true) − (ZMP_plan − S_plan),
  the true centre of pressure of the feet's contact forces against the
  soles' true positions); multibody also ``deviation_robot_view`` (2, K),
  what the robot sees: the measured FSR ZMP (in the robot's belief, its
  support sole on the plan) minus the plan's, ZMP_meas − ZMP_plan;
  ``local_zmp_x``, ``local_ref_x`` (K,) actual (true) and planned ZMP x
  relative to the support point [m];
* ``force_true``, ``force_estimate`` (2, K) [N]; ``mass_true``,
  ``mass_estimate``, ``scheduled_mass`` (K,) [kg]; ``trigger_time`` (K,) [s];
* multibody only: ``cop_true`` (2, K) the true CoP, ``cop_margin`` (K,) its
  margin inside the polygon of the contacts touching the floor [m],
  ``cop_normal_force`` (K,) [N] (:mod:`~cartpush_drake.systems.contact_cop`);
  ``estimate_count`` (K,) the estimates published so far;
  ``com_measured``, ``com_true`` (3, K) [m]; ``hand_height``
  (K,) [m]; ``foot_forces`` (2, K), ``fsr_total`` (K,) [N]; ``feet``,
  ``feet_target`` (6, K) [m]; ``torso`` (4, K) [x, y, z, tilt°];
  ``torso_tilt_deg`` (K,); ``cart_x`` (K,) [m]; with the measured-ZMP trim
  (``trim.enabled``) ``zmp_trim`` (2, K), the trim while the left and while
  the right foot supports [m]; and any probe's signals.
"""

from __future__ import annotations

import dataclasses as dc
import logging
import math
import time

import numpy as np
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.analysis import Simulator

from cartpush_drake.diagrams import BuiltDiagram, make_diagram
from cartpush_drake.evaluation.metrics import (
    clean_for_json,
    local_zmp_deviation,
    reduced_fall_time,
    run_metrics,
    support_points,
)
from cartpush_drake.gait import FootstepPlan
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.cart import place_cart, set_load_mass
from cartpush_drake.robots.dropped_load import drop_load_onto_deck, park_drop_load
from cartpush_drake.robots.mass_perturbation import apply_links
from cartpush_drake.scenario import Scenario, resolve_robot

#: Messages of this package (progress at INFO).
log = logging.getLogger("cartpush_drake")


@dc.dataclass
class RunResult:
    """What a run produced.

    Args:
        scenario: the scenario that ran.
        metrics: the public metrics (``metrics.json``).
        series: logged signals (see the module docstring).
        plan: the footstep plan that was walked: the footstep planner's
            state at the end of the run (footsteps already lifted never
            change, so it holds every executed step; a straight walk's is
            ``FootstepPlan(walk, duration)``).
        recording_html: the Meshcat recording (multibody runs with
            ``record=True``), or None.
        route_plan: the planned route (cart path and footsteps) of a
            scenario with a ``route:``, or None.
    """

    scenario: Scenario
    metrics: dict
    series: dict
    plan: FootstepPlan
    recording_html: str | None = None
    route_plan: object | None = None


def initialize_multibody(built: BuiltDiagram, context) -> None:
    """Puts the NAO at its t = 0 pose and the cart at its handle with its
    initial load, in the root ``context`` of a multibody ``built`` diagram."""
    plant, parts = built.plant, built.parts
    pc = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(pc, parts["nao"], parts["q0_nao"])
    plant.SetVelocities(pc, parts["nao"], np.zeros(plant.num_velocities(parts["nao"])))
    # the simulated links differ from the model (the default context keeps it)
    if parts.get("links"):
        apply_links(plant, pc, parts["nao"], parts["links"])
    cart = parts["cart"]
    if cart is not None:
        place_cart(plant, pc, cart, parts["X_WC0"])
        set_load_mass(plant, pc, cart, cart.config.load_mass)
    if parts.get("drop_box") is not None:
        park_drop_load(plant, pc, cart, parts["drop_box"])


@dc.dataclass
class _Event:
    """Something done to the plant between two ``AdvanceTo`` (time order)."""

    time: float
    apply: object
    load_kg: float | None = None  # the load on the cart from then on (None: no change)


def _events(built: BuiltDiagram, context) -> list[_Event]:
    """The multibody run's events, in time order: the load schedule (a mass
    change of the deck's load body, once or at every control tick of a ramp,
    or the drop of the free box) and the shove on the torso (on, then off)."""
    s, plant, parts = built.scenario, built.plant, built.parts
    pc = plant.GetMyMutableContextFromRoot(context)
    events: list[_Event] = []
    cart = parts["cart"]
    T = s.preview.period
    if cart is not None:
        base = cart.config.load_mass  # the deck body's own initial mass

        def set_deck(m):
            return lambda: set_load_mass(plant, pc, cart, base + m)

        previous = 0.0  # the scheduled load before the event [kg]
        for e in s.load.schedule():
            if e.drop:  # the last event (validated): the box carries the added mass
                box, h = parts["drop_box"], e.drop_height
                events.append(_Event(e.time, lambda box=box, h=h: drop_load_onto_deck(
                    plant, pc, cart, box, h), e.mass_kg))
            elif e.ramp > 0:  # the ramp's value at the end of each control tick
                n = int(math.ceil(e.ramp / T - 1e-9))
                for j in range(n):
                    m = previous + (e.mass_kg - previous) * min((j + 1) * T / e.ramp, 1.0)
                    events.append(_Event(e.time + j * T, set_deck(m), m))
            else:
                events.append(_Event(e.time, set_deck(e.mass_kg), e.mass_kg))
            previous = e.mass_kg
    mb = s.multibody
    if mb.shove_time >= 0:
        torso = plant.GetBodyByName(nao_model.TORSO_BODY, parts["nao"])

        def shove(fx: float, fy: float):
            f = ExternallyAppliedSpatialForce()
            f.body_index = torso.index()
            f.p_BoBq_B = np.zeros(3)
            f.F_Bq_W = SpatialForce(np.zeros(3), np.array([fx, fy, 0.0]))
            plant.get_applied_spatial_force_input_port().FixValue(pc, [f])

        events.append(_Event(mb.shove_time, lambda: shove(*mb.shove_force)))
        events.append(_Event(mb.shove_time + mb.shove_duration, lambda: shove(0.0, 0.0)))
    return sorted(events, key=lambda e: e.time)


#: Runs at least this long [s] report their progress (about every tenth).
PROGRESS_MIN_DURATION = 5.0


class _Progress:
    """The progress of a long run: in a terminal a tqdm bar (simulated time,
    real-time factor, time left), else an INFO log line about every tenth
    (the same figures); nothing with ``--quiet`` (log level above INFO)."""

    def __init__(self, name: str, duration: float):
        import sys

        self.name, self.duration = name, duration
        self.enabled = (duration >= PROGRESS_MIN_DURATION
                        and log.getEffectiveLevel() <= logging.INFO)
        self.bar = None
        if self.enabled and getattr(sys.stderr, "isatty", lambda: False)():
            from tqdm import tqdm

            self.bar = tqdm(total=round(duration, 3), desc=name, unit="s", file=sys.stderr,
                            bar_format="{desc}: {n:.1f}/{total:.1f} s simulated |{bar}| "
                                       "{postfix} [{elapsed}<{remaining}]", leave=False)
        self.step = (max(duration / 50.0, 0.2) if self.bar is not None
                     else max(duration / 10.0, 1.0))
        self.next = self.step
        self.wall0 = time.perf_counter()

    def targets(self, t_from: float, t_to: float) -> list[tuple[float, bool]]:
        """The times to stop at on the way from ``t_from`` to ``t_to`` [s], each
        with whether it is a report's."""
        out = []
        while self.enabled and self.next < t_to - 1e-9:
            if self.next > t_from + 1e-9:
                out.append((self.next, True))
            self.next += self.step
        return out + [(t_to, False)]

    def report(self, t: float) -> None:
        if not self.enabled:
            return
        wall = time.perf_counter() - self.wall0
        rtf = t / wall if wall > 0 else float("nan")
        if self.bar is not None:
            self.bar.set_postfix_str(f"real-time factor {rtf:.2f}", refresh=False)
            self.bar.update(t - self.bar.n)
            return
        log.info("%s: %.1f / %.1f s simulated (%d %%), real-time factor %.2f, about %.0f s "
                 "left", self.name, t, self.duration, round(100 * t / self.duration), rtf,
                 (self.duration - t) / rtf if rtf > 0 else float("nan"))

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _advance(simulator: Simulator, events: list[_Event], duration: float,
             progress: _Progress | None = None) -> bool:
    """Runs the events' segments to ``duration`` (stopping at the progress
    reports' times too); True when a fall ended it."""
    stops = [(e.time, e) for e in events if e.time < duration] + [(duration, None)]
    for t_stop, event in stops:
        t_now = simulator.get_context().get_time()
        if t_stop > t_now:
            for t, report in (progress.targets(t_now, t_stop) if progress
                              else [(t_stop, False)]):
                status = simulator.AdvanceTo(t)
                if status.reason() == status.ReturnReason.kReachedTerminationCondition:
                    return True
                if report:
                    progress.report(t)
        if event is not None:
            event.apply()
    return False


def _read_logs(built: BuiltDiagram, context) -> dict:
    """The logged samples at the control ticks k = 1..K: ``t`` and (n, K) or
    (K,) arrays by name."""
    t, data = built.log.read(context)
    keep = t > 1e-12  # the t = 0 initialization sample is not a tick
    out = {"t": t[keep]}
    for name, x in data.items():
        x = x[:, keep]
        out[name] = x[0] if x.shape[0] == 1 else x
    return out


def _reduced_series(s: dict, plan: FootstepPlan) -> dict:
    s["support"] = support_points(plan, s["t"])
    s["deviation"] = s["zmp_true"] - s["zmp_ref"]
    s["local_zmp_x"] = s["zmp_true"][0] - s["support"][0]
    s["local_ref_x"] = s["zmp_ref"][0] - s["support"][0]
    return s


def _multibody_series(s: dict, plan: FootstepPlan) -> dict:
    t = s["t"]
    s["support"] = support_points(plan, t)
    w_l = np.array([plan.support_phase(float(ti))[1] for ti in t])
    feet = s["feet"]
    s["support_measured"] = w_l * feet[0:2] + (1.0 - w_l) * feet[3:5]
    # the judge: the true CoP of the contact forces; the FSR ZMP is the robot's view
    s["deviation"] = local_zmp_deviation(s["cop_true"], s["support_measured"],
                                         s["zmp_plan"], s["support"])
    # the FSR ZMP is in the robot's belief (its support sole on the plan), so its
    # support point is the planned one: d = ZMP_meas − ZMP_plan
    s["deviation_robot_view"] = local_zmp_deviation(s["zmp_measured"], s["support"],
                                                    s["zmp_plan"], s["support"])
    s["local_zmp_x"] = s["cop_true"][0] - s["support_measured"][0]
    s["local_ref_x"] = s["zmp_plan"][0] - s["support"][0]
    if plan.is_route:  # the walk's frame: x along the plan's heading, y across it
        psi = plan.headings(t)
        for name in ("deviation", "deviation_robot_view"):
            s[name] = _along_heading(s[name], psi)
        s["local_zmp_x"] = _along_heading(s["cop_true"] - s["support_measured"], psi)[0]
        s["local_ref_x"] = _along_heading(s["zmp_plan"] - s["support"], psi)[0]
    s["torso_tilt_deg"] = s["torso"][3]
    s["fsr_total"] = s["foot_forces"].sum(axis=0)
    if "hand_forces_true" in s:
        hands = s.pop("hand_forces_true")
        s["force_true"] = (hands[0:2] + hands[3:5])
    else:
        s["force_true"] = np.zeros((2, len(t)))
    return s


def _along_heading(v: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """World (x, y) columns ``v`` (2, K) in the walk's frame at the headings
    ``psi`` (K,) [rad]: x along (cos ψ, sin ψ), y across it; exactly ``v``
    where ψ is 0."""
    c, sn = np.cos(psi), np.sin(psi)
    out = np.stack([c * v[0] + sn * v[1], -sn * v[0] + c * v[1]])
    return np.where(psi == 0.0, v, out)


def _mass_true(events: list[_Event], t: np.ndarray) -> np.ndarray:
    """The true load on the cart at each sample [kg]: the load the events had
    set before the sample (a sample at an event's time is taken before it)."""
    times = [e.time for e in events if e.load_kg is not None]
    loads = [e.load_kg for e in events if e.load_kg is not None]
    idx = np.searchsorted(np.asarray(times), t - 1e-9, side="left") - 1
    return np.where(idx >= 0, np.asarray([0.0, *loads])[idx + 1], 0.0)


def simulate(scenario: Scenario, *, record: bool = False, observer=None,
             probes=None) -> RunResult:
    """Builds and simulates ``scenario`` (either model); computes its metrics.

    Args:
        scenario: a validated scenario.
        record: multibody: record the run in a headless Meshcat and return the
            self-contained page as ``recording_html``.
        observer: a replacement force observer ``f(scenario) -> LeafSystem``
            (see :mod:`cartpush_drake.diagrams.control_stack`).
        probes: extra signals to log (see :data:`cartpush_drake.diagrams.built.Probes`);
            they appear in ``series`` under their names.
    """
    from cartpush_drake.reporting import recording

    scenario = resolve_robot(scenario)  # the robot-side copies from scenario.robot
    meshcat = recording.make_meshcat() if record and scenario.model == "multibody" else None
    built = make_diagram(scenario, meshcat=meshcat, observer=observer, probes=probes)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    events = []
    if built.model == "multibody":
        initialize_multibody(built, context)
        events = _events(built, context)
    if meshcat is not None:
        meshcat.StartRecording(frames_per_second=recording.FPS)
    wall0 = time.perf_counter()
    simulator.Initialize()
    progress = _Progress(scenario.name or scenario.model, scenario.duration)
    try:
        fell = _advance(simulator, events, scenario.duration, progress)
    finally:
        progress.close()
    wall = time.perf_counter() - wall0
    if meshcat is not None:
        meshcat.StopRecording()
    s = _read_logs(built, context)
    plan = built.plan_in(context)  # the final plan, every executed step in it
    trig = s["trigger_time"][-1]
    trigger_time = float(trig) if math.isfinite(trig) else None
    if built.model == "reduced":
        s = _reduced_series(s, plan)
        fall = reduced_fall_time(s["t"], s["zmp_true"], plan)
    else:
        s = _multibody_series(s, plan)
        s["mass_true"] = _mass_true(events, s["t"])
        monitor = built.parts["monitor"]  # a termination is a fall or the route done
        fell = fell and monitor.fell(monitor.GetMyContextFromRoot(context))
        fall = float(context.get_time()) if fell else None
    metrics = run_metrics(scenario, plan, s, trigger_time=trigger_time, fall_time=fall,
                          wall_time=wall)
    if built.model == "multibody" and metrics.get("mass_true_kg"):
        from cartpush_drake.evaluation.events import cart_progress

        metrics.update(cart_progress(s["t"], s["cart_x"], plan, metrics["load_time_s"]))
        if metrics["cart_stalled"]:
            metrics.setdefault("warnings", []).append(
                f"the robot could not push the cart: it rolled "
                f"{metrics['cart_distance_after_load_m']:.3f} m of the "
                f"{metrics['planned_distance_after_load_m']:.3f} m planned after the load "
                f"at {metrics['load_time_s']:g} s")
    route_plan = (None if built.planner.route_plan is None else  # with live commands
                  built.planner.route_plan_in(built.planner.GetMyContextFromRoot(context)))
    if route_plan is not None and "cart_pose" in s:
        from cartpush_drake.evaluation.metrics import route_metrics

        metrics.update(route_metrics(s["t"], s["cart_pose"], route_plan))
    if scenario.floor.obstacles and "cart_pose" in s:
        from cartpush_drake.evaluation.metrics import obstacle_metrics
        from cartpush_drake.path_planning import Geometry

        obstacles = obstacle_metrics(s["t"], s["cart_pose"], s["feet"], scenario.floor.obstacles,
                                     table=scenario.cart.table_size[:2], robot=Geometry().robot)
        metrics.update(obstacles)
        if obstacles["obstacle_contact"]:
            metrics["success"] = False
            what = obstacles["obstacle_contact_name"] or "an obstacle"
            metrics.setdefault("warnings", []).append(
                f"the cart or the robot touched {what} at "
                f"{obstacles['obstacle_contact_time_s']:.2f} s")
    adapter = built.stack.adapter
    if adapter is not None:
        from cartpush_drake.evaluation.metrics import gait_metrics

        gait, warnings = gait_metrics(s["t"], s["gait_step_length"], s["overloaded"],
                                      scenario.walk.step_length, adapter.uncovered)
        metrics.update(gait)
        metrics.setdefault("warnings", []).extend(warnings)
    late = [e.time for e in scenario.load.schedule() if e.time >= scenario.duration]
    if late:  # a run cut short (--duration, a sweep's override): said, not silent
        metrics.setdefault("warnings", []).append(
            f"the load event(s) at {', '.join(f'{x:g}' for x in late)} s come after the end "
            f"of the run ({scenario.duration:g} s) and were not applied")
    html = None
    if meshcat is not None:
        recording.add_overlays(meshcat, plan, s["t"], s["zmp_measured"].T, s["feet"].T)
        cart, schedule = built.parts["cart"], scenario.load.schedule()
        recording.add_load_visibility(meshcat, built.plant, cart, built.parts.get("drop_box"),
                                      schedule, float(s["t"][-1]))
        recording.place_camera(meshcat, *recording.scene_box(s["feet"], s.get("cart_x"), cart))
        panel = recording.load_panel(s["t"], s["mass_true"], s["mass_estimate"],
                                     s["scheduled_mass"], schedule)
        html = recording.export_html(meshcat, panel=panel)
    return RunResult(scenario, clean_for_json(metrics), s, plan, recording_html=html,
                     route_plan=route_plan)
