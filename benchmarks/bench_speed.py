"""Speed: the closed loop against the physics alone, each system's tick, the gains.

Measured in one run (ratios are what compare across machines):

* ``plant_only_realtime_factor``: the same plant and step as the closed loop
  (the NAO with its in-plant PD holding the t = 0 posture, the cart held by
  the hands, its rolling resistance), nothing else in the diagram, 10 s;
* ``multibody_realtime_factor``: the closed loop of ``fig8_experiment``
  walking 10 s (the load comes at 7.65 s), recording off;
* ``closed_loop_over_plant_only``: their ratio;
* ``tick_us_<system>``: the median time of one discrete update of each
  LeafSystem at the control rate, evaluated on the context of the closed
  loop after 3 s; ``controller_tick_us``: observer + estimator + scheduler +
  preview controller; ``tick_us_contact_forces``: the one pass over the
  contacts that the FSRs and the rolling resistance read at their ticks (a
  cache entry, not an update: their own ``tick_us`` leave it out);
* ``gain_lookup_us`` / ``gain_recompute_us``: a table look-up (interpolated)
  and a full recomputation (DARE and preview gains) for a new mass;
  ``recompute_over_lookup``;
* ``reduced_realtime_factor``: ``fig4_model_validation`` (16 s);
* ``recording_over_no_recording``: the closed loop's real-time factor with
  the Meshcat recording on over that with it off (the same 10 s);
* ``peak_rss_mb``: the peak resident memory of a 30 s ``fig8_experiment``
  run with recording, in a fresh process (``cartpush-drake simulate``);
* ``closed_loop_drake_s_per_sim_s`` / ``closed_loop_python_s_per_sim_s``:
  the closed loop's wall time per simulated second split, under cProfile,
  into the simulator's own (C++: the physics, the framework's event and
  port machinery, the C++ systems; ``AdvanceTo``'s time less the Python it
  calls) and the Python callbacks' (every LeafSystem's updates and outputs);
  ``plant_only_s_per_sim_s`` for scale and
  ``closed_loop_over_plant_only_without_python`` = plant only / the C++
  part: the ratio if every Python callback cost nothing;
* ``walking_replay_realtime_factor``: the fair denominator: the physics of
  ``plant_only_realtime_factor`` (the same plant, rolling resistance, initial
  posture, cart pose and the load at 7.65 s, applied between ``AdvanceTo``
  segments as in the closed loop) driven through the walk itself: once per
  benchmark the closed loop runs ``--seconds`` with the ``desired_state``
  that WalkingIK sends to the plant logged at every control tick (the
  pre-update value at t_k, which is what the plant's own update at t_k
  sees), and the replay feeds it back through C++ sources only: q_d a
  ``PiecewisePolynomial.FirstOrderHold`` of the logged q_d(t_k) and v_d a
  ``ZeroOrderHold`` of the logged v_d, its breaks 1e-7 s after the ticks so
  that at t_k it still holds the slope of the tick before (the closed loop's
  hold is updated at t_k together with the plant, which samples the old
  one); two ``TrajectorySource`` into a ``Multiplexer``. The derivative of
  the first-order hold would hold the new slope at t_k instead (5th plant
  step of each tick) and drifts (2.7e-2 in the final velocities after 3 s);
* ``closed_loop_over_walking_replay``: the closed loop's real-time factor
  over the replay's, each the median of the alternated repetitions;
* ``walking_replay_state_error``: the largest absolute difference of the
  final plant state ``[q; v]`` of the replay and of the logged closed loop
  (rad, m, rad/s, m/s mixed: a check that the replay is the same physics,
  ~1e-13);
* ``tick_python_us_<system>``: the Python time per 10 ms control tick of
  each LeafSystem of the closed loop, measured in the loop over one whole
  ``--seconds`` run per repetition (medians): before the diagram is built
  the ``Declare*`` methods of ``LeafSystem`` that take a callback (output
  calc, periodic / per-step / initialization / forced publish, discrete and
  unrestricted updates) are patched to wrap it in a timer keyed by the
  declaring system, so every callback Drake calls is timed with two
  ``perf_counter`` reads; the time is exclusive (a callback whose input
  ``Eval`` runs another system's Python callback is charged without it) and
  includes the C++ a callback calls (the pydrake kinematics of WalkingIK, an
  input ``Eval``'s framework work, and a C++ output computed on demand, such
  as the plant's body poses, charged to the first system that evaluates it in
  the tick), but not pybind11's own call into the callback. It is wall time,
  as every real-time factor here: another process's time slice that lands
  inside a callback is counted (a quiet machine is assumed). A no-op
  callback's measured time (the timer's cost inside its own interval,
  ``tick_python_timer_us_per_call``) is subtracted per call.
  ``tick_python_us_total``: their sum; ``tick_python_calls``: the callbacks
  called per tick; ``tick_python_overhead_us``: what the timers add to a
  tick's wall time (calls × the wrapped no-op's wall time less a plain
  no-op's), so that the instrumented run is that much slower than the
  others; nothing else is measured in that run;
* ``multibody_realtime_factor_baseline``: the closed loop of the commit
  ``--baseline`` (default: the last commit before the speed work), checked
  out into a temporary git worktree and run in the same benchmark,
  alternating with the current code; ``multibody_over_baseline``.

Medians over ``--repeats``; machine and drake version recorded.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _common import emit

#: The LeafSystems of the controller's tick (the paper's four systems).
CONTROLLER = ("force_observer", "mass_estimator", "gain_scheduler", "preview_controller")
#: The last commit before the current round of speed work (the baseline of
#: ``multibody_realtime_factor_baseline``; the first round's was 8b9303e).
BASELINE = "05eb892"
REPO = Path(__file__).resolve().parent.parent

_RTF_SNIPPET = (
    "import sys; from cartpush_drake.scenario import load_scenario; "
    "from cartpush_drake.simulation import simulate; s = load_scenario(sys.argv[1]); "
    "s.duration = float(sys.argv[2]); print(simulate(s).metrics['realtime_factor'])")


def plant_only_rtf(scenario, seconds: float) -> float:
    """Real-time factor of the physics alone (see the module doc)."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    from cartpush_drake.diagrams.multibody import add_physics, make_multibody_diagram
    from cartpush_drake.robots import nao as nao_model
    from cartpush_drake.robots.cart import place_cart
    from cartpush_drake.systems.rolling_resistance import (
        RollingResistanceConfig,
        add_rolling_resistance,
    )

    closed = make_multibody_diagram(scenario)  # the t = 0 posture and cart pose
    q0, X_WC0 = closed.parts["q0_nao"], closed.parts["X_WC0"]
    builder = DiagramBuilder()
    phys = add_physics(builder, scenario)
    plant, nao = phys.plant, phys.nao
    add_rolling_resistance(builder, plant, phys.cart, RollingResistanceConfig(
        c_rr=scenario.floor.c_rr(), omega_eps=scenario.multibody.rolling_omega_eps,
        period=scenario.preview.period))
    held = nao_model.desired_state_for(plant, nao, q0)  # [q_d; 0], actuator order
    desired = builder.AddSystem(ConstantVectorSource(held))
    builder.Connect(desired.get_output_port(), plant.get_desired_state_input_port(nao))
    diagram = builder.Build()
    sim = Simulator(diagram)
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    plant.SetPositions(pc, nao, q0)
    place_cart(plant, pc, phys.cart, X_WC0)
    sim.Initialize()
    t0 = time.perf_counter()
    sim.AdvanceTo(seconds)
    return seconds / (time.perf_counter() - t0)


def closed_loop_rtf(name: str, seconds: float) -> float:
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import simulate

    s = load_scenario(name)
    s.duration = seconds
    return float(simulate(s).metrics["realtime_factor"])


def recorded_rtf(name: str, seconds: float) -> float:
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import simulate

    s = load_scenario(name)
    s.duration = seconds
    return float(simulate(s, record=True).metrics["realtime_factor"])


def python_split(name: str, seconds: float) -> tuple[float, float]:
    """(C++ s, Python s) per simulated second of the closed loop, by cProfile:
    the simulator's own time inside ``AdvanceTo`` and everything it calls
    back in Python."""
    import cProfile
    import pstats

    from pydrake.systems.analysis import Simulator

    from cartpush_drake.diagrams import make_diagram
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import initialize_multibody

    s = load_scenario(name)
    s.duration = seconds
    built = make_diagram(s)
    sim = Simulator(built.diagram)
    initialize_multibody(built, sim.get_mutable_context())
    sim.Initialize()
    prof = cProfile.Profile()
    prof.enable()
    sim.AdvanceTo(seconds)
    prof.disable()
    stats = pstats.Stats(prof).stats
    own = total = 0.0
    for (_, _, func), (_, _, tottime, cumtime, _) in stats.items():
        if "AdvanceTo" in func:
            own, total = tottime, cumtime
    return own / seconds, (total - own) / seconds


def peak_rss_mb(name: str, seconds: float) -> float:
    """Peak RSS [MB] of one recorded run in a fresh process."""
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, "-m", "cartpush_drake", "simulate", name,
                        "--duration", str(seconds), "--out", str(Path(tmp) / "out")],
                       check=True, capture_output=True)
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0


def _desired_state_probe(builder, measured, stack) -> dict:
    """Logs WalkingIK's ``desired_state`` (a probe of :func:`make_diagram`)."""
    return {"desired_state": builder.GetSubsystemByName("walking_ik")
            .GetOutputPort("desired_state")}


def log_walk(name: str, seconds: float) -> dict:
    """The closed loop of ``name`` run ``seconds`` as :func:`simulate` runs it
    (its events between ``AdvanceTo`` segments) with the plant's desired
    state logged at every control tick: ``t`` (K + 1,) [s] from 0, ``desired``
    (2 nu, K + 1) ``[q_d; v_d]`` (rad, rad/s), the ``built`` diagram and the
    final plant state ``x`` ``[q; v]``."""
    from pydrake.systems.analysis import Simulator

    from cartpush_drake.diagrams import make_diagram
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import _advance, _events, initialize_multibody

    s = load_scenario(name)
    s.duration = seconds
    servos = s.plant.servos
    if servos.has_backlash or servos.has_friction_system or \
            s.multibody.backlash_compensation_rad > 0.0:
        raise ValueError(f"{name}: a system between WalkingIK and the plant (backlash, "
                         "joint friction): the replay would miss it")
    built = make_diagram(s, probes=_desired_state_probe)
    sim = Simulator(built.diagram)
    ctx = sim.get_mutable_context()
    initialize_multibody(built, ctx)
    events = _events(built, ctx)
    sim.Initialize()
    if _advance(sim, events, seconds):
        raise RuntimeError(f"{name}: the closed loop fell before {seconds} s")
    t, data = built.log.read(ctx)
    pc = built.plant.GetMyContextFromRoot(ctx)
    return {"t": t, "desired": data["desired_state"], "built": built,
            "x": built.plant.GetPositionsAndVelocities(pc).copy()}


def walking_replay(walk: dict, seconds: float) -> tuple[float, float]:
    """(real-time factor, max abs final-state error) of the physics alone fed
    the logged walk (see the module doc)."""
    import types

    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import Multiplexer, TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    from cartpush_drake.diagrams.multibody import add_physics
    from cartpush_drake.robots.cart_realism import plant_c_rr
    from cartpush_drake.simulation import _advance, _events, initialize_multibody
    from cartpush_drake.systems.rolling_resistance import (
        RollingResistanceConfig,
        add_rolling_resistance,
    )

    built, t, X = walk["built"], walk["t"], walk["desired"]
    s = built.scenario
    nu = X.shape[0] // 2
    if abs(t[-1] - seconds) > 1e-9:
        raise ValueError(f"the log ends at {t[-1]} s, not {seconds} s")
    builder = DiagramBuilder()
    phys = add_physics(builder, s)
    plant = phys.plant
    add_rolling_resistance(builder, plant, phys.cart, RollingResistanceConfig(
        c_rr=plant_c_rr(s), omega_eps=s.multibody.rolling_omega_eps,
        period=s.preview.period))  # the closed loop's (the drawn floor)
    q_d = builder.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(t, X[:nu])))
    # v_d(t) on (t_k, t_k+1] is the slope logged at t_k+1, at 0 the one logged at 0
    eps = 1e-7  # [s], far below the 2 ms plant step
    v_d = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(
        np.concatenate([t[:1], t + eps]), np.concatenate([X[nu:], X[nu:, -1:]], axis=1))))
    mux = builder.AddSystem(Multiplexer([nu, nu]))
    builder.Connect(q_d.get_output_port(), mux.get_input_port(0))
    builder.Connect(v_d.get_output_port(), mux.get_input_port(1))
    builder.Connect(mux.get_output_port(), plant.get_desired_state_input_port(phys.nao))
    sim = Simulator(builder.Build())
    ctx = sim.get_mutable_context()
    # the closed loop's initial state and events, on this plant
    replay = types.SimpleNamespace(plant=plant, scenario=s, parts={
        **built.parts, "nao": phys.nao, "cart": phys.cart, "drop_box": phys.drop_box})
    initialize_multibody(replay, ctx)
    events = _events(replay, ctx)
    sim.Initialize()
    t0 = time.perf_counter()
    _advance(sim, events, seconds)
    wall = time.perf_counter() - t0
    x = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(ctx))
    return seconds / wall, float(np.abs(x - walk["x"]).max())


#: The ``LeafSystem`` methods whose callback arguments :class:`CallbackTimer` wraps.
_DECLARES = tuple(f"Declare{kind}" for kind in (
    "VectorOutputPort", "AbstractOutputPort",
    "PeriodicDiscreteUpdateEvent", "PeriodicUnrestrictedUpdateEvent", "PeriodicPublishEvent",
    "PerStepDiscreteUpdateEvent", "PerStepUnrestrictedUpdateEvent", "PerStepPublishEvent",
    "InitializationDiscreteUpdateEvent", "InitializationUnrestrictedUpdateEvent",
    "InitializationPublishEvent", "ForcedDiscreteUpdateEvent",
    "ForcedUnrestrictedUpdateEvent", "ForcedPublishEvent"))
#: The ones taking an Event object, whose callback it cannot reach (refused).
_UNWRAPPABLE = ("DeclarePeriodicEvent", "DeclarePerStepEvent", "DeclareInitializationEvent")


class CallbackTimer:
    """Exclusive wall time [s] and calls of the Python callbacks, by the
    system that declared them (see the module doc). Use as a context manager
    around the building of a diagram; time the run after ``reset()``."""

    def __init__(self):
        self.seconds: dict = {}
        self.calls: dict = {}
        self._stack: list[float] = []  # the running callbacks' children's time
        self._saved: dict = {}

    def wrap(self, fn, key):
        stack, seconds, calls, clock = self._stack, self.seconds, self.calls, time.perf_counter
        seconds.setdefault(key, 0.0)
        calls.setdefault(key, 0)

        def timed(*args, **kwargs):
            stack.append(0.0)
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                dt = clock() - t0
                seconds[key] += dt - stack.pop()
                calls[key] += 1
                if stack:
                    stack[-1] += dt
        return timed

    def reset(self) -> None:
        for key in self.seconds:
            self.seconds[key], self.calls[key] = 0.0, 0

    def __enter__(self):
        from pydrake.systems.framework import LeafSystem

        def patched(original):
            def declare(system, *args, **kwargs):
                def wrap(x):
                    return self.wrap(x, system) if callable(x) and not isinstance(x, type) \
                        else x
                return original(system, *map(wrap, args),
                                **{k: wrap(v) for k, v in kwargs.items()})
            return declare

        def refused(name):
            def declare(system, *args, **kwargs):
                raise NotImplementedError(f"{type(system).__name__}.{name}: its callback "
                                          "cannot be timed")
            return declare

        for name in _DECLARES + _UNWRAPPABLE:
            self._saved[name] = getattr(LeafSystem, name)
            setattr(LeafSystem, name, patched(self._saved[name]) if name in _DECLARES
                    else refused(name))
        return self

    def __exit__(self, *exc):
        from pydrake.systems.framework import LeafSystem

        for name, original in self._saved.items():
            setattr(LeafSystem, name, original)
        self._saved.clear()


def timer_cost(n: int = 20000) -> tuple[float, float]:
    """(the timer's cost inside its own interval, what it adds to a call's
    wall time) [s] per call, measured on a no-op callback."""
    timer = CallbackTimer()

    def noop(context, output):
        return None

    timed = timer.wrap(noop, "noop")
    walls = []
    for fn in (noop, timed, noop, timed):
        t0 = time.perf_counter()
        for _ in range(n):
            fn(None, None)
        walls.append(time.perf_counter() - t0)
    timer.reset()
    for _ in range(n):
        timed(None, None)
    inside = timer.seconds["noop"] / n
    added = (min(walls[1], walls[3]) - min(walls[0], walls[2])) / n
    return inside, added


def python_ticks(name: str, seconds: float, timer_inside: float) -> tuple[dict, int]:
    """({system name: Python seconds}, callbacks called) of one closed-loop run
    of ``seconds``, every callback timed by a :class:`CallbackTimer`, each
    call's time less ``timer_inside`` [s] (the timer's own, :func:`timer_cost`)."""
    from pydrake.systems.analysis import Simulator

    from cartpush_drake.diagrams import make_diagram
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import _advance, _events, initialize_multibody

    s = load_scenario(name)
    s.duration = seconds
    with CallbackTimer() as timer:
        built = make_diagram(s)
    sim = Simulator(built.diagram)
    ctx = sim.get_mutable_context()
    initialize_multibody(built, ctx)
    events = _events(built, ctx)
    sim.Initialize()
    timer.reset()  # the loop only
    _advance(sim, events, seconds)
    names = {system: system.get_name() for system in built.diagram.GetSystems()}
    out = {names[k]: v - timer_inside * timer.calls[k]
           for k, v in timer.seconds.items() if k in names}
    return out, sum(c for k, c in timer.calls.items() if k in names)


class Baseline:
    """The closed loop of another commit, from a temporary git worktree."""

    def __init__(self, rev: str):
        self.rev = rev
        self._tmp = tempfile.TemporaryDirectory()
        self.path = Path(self._tmp.name) / "baseline"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach",
                        str(self.path), rev], check=True, capture_output=True)
        self.commit = subprocess.run(["git", "-C", str(self.path), "rev-parse", "HEAD"],
                                     check=True, capture_output=True, text=True).stdout.strip()

    def rtf(self, name: str, seconds: float) -> float:
        env = {**os.environ, "PYTHONPATH": str(self.path)}
        r = subprocess.run([sys.executable, "-c", _RTF_SNIPPET, name, str(seconds)],
                           check=True, capture_output=True, text=True, env=env,
                           cwd=str(self.path))
        return float(r.stdout.strip().splitlines()[-1])

    def close(self) -> None:
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force",
                        str(self.path)], capture_output=True)
        self._tmp.cleanup()


def tick_costs(name: str, repeats: int) -> dict:
    """Median µs of one discrete update per LeafSystem at the control rate."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import LeafSystem

    from cartpush_drake.diagrams import make_diagram
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import initialize_multibody

    s = load_scenario(name)
    built = make_diagram(s)
    sim = Simulator(built.diagram)
    ctx = sim.get_mutable_context()
    initialize_multibody(built, ctx)
    sim.Initialize()
    sim.AdvanceTo(3.0)
    out = {}
    for system in built.diagram.GetSystems():
        if not isinstance(system, LeafSystem) or system.num_discrete_state_groups() == 0:
            continue
        sub = system.GetMyContextFromRoot(ctx)
        try:
            system.EvalUniquePeriodicDiscreteUpdate(sub)
        except RuntimeError:
            continue  # several periods or none
        times = []
        for _ in range(repeats):
            sub.get_mutable_discrete_state()  # invalidates the cached update
            t0 = time.perf_counter()
            system.EvalUniquePeriodicDiscreteUpdate(sub)
            times.append(time.perf_counter() - t0)
        out[system.get_name()] = 1e6 * statistics.median(times)
    cf = built.diagram.GetSubsystemByName("contact_forces")
    sub = cf.GetMyContextFromRoot(ctx)
    cf.loads_cache_entry.disable_caching(sub)  # every Eval recomputes the pass
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        cf.loads_cache_entry.Eval(sub)
        times.append(time.perf_counter() - t0)
    cf.loads_cache_entry.enable_caching(sub)
    out["contact_forces"] = 1e6 * statistics.median(times)
    return out


def gain_costs(repeats: int) -> tuple[float, float]:
    from cartpush_drake.preview import GainTable, PreviewConfig

    table = GainTable(PreviewConfig())
    masses = np.linspace(0.3, 7.7, repeats)

    def median_us(fn):
        times = []
        for m in masses:
            t0 = time.perf_counter()
            fn(float(m))
            times.append(time.perf_counter() - t0)
        return 1e6 * statistics.median(times)

    return (median_us(lambda m: table.lookup(m, "interpolate")),
            median_us(lambda m: table.lookup(m, "recompute")))


def main(argv=None) -> dict:
    from importlib.metadata import version

    from cartpush_drake import __version__
    from cartpush_drake.scenario import load_scenario

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--baseline", default=BASELINE,
                   help="git revision of the baseline closed loop ('' to skip)")
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    s = load_scenario("fig8_experiment")
    walk = log_walk("fig8_experiment", a.seconds)  # the replay's desired states
    inside, added = timer_cost()
    base = Baseline(a.baseline) if a.baseline else None
    plant_rtf, loop_rtf, rec_rtf, base_rtf, split = [], [], [], [], []
    replay_rtf, py_seconds, py_calls = [], [], []
    try:
        for _ in range(a.repeats):  # alternate, so that drifts hit all alike
            plant_rtf.append(plant_only_rtf(s, a.seconds))
            loop_rtf.append(closed_loop_rtf("fig8_experiment", a.seconds))
            rtf, replay_error = walking_replay(walk, a.seconds)
            replay_rtf.append(rtf)
            secs, calls = python_ticks("fig8_experiment", a.seconds, inside)
            py_seconds.append(secs)
            py_calls.append(calls)
            rec_rtf.append(recorded_rtf("fig8_experiment", a.seconds))
            split.append(python_split("fig8_experiment", a.seconds))
            if base is not None:
                base_rtf.append(base.rtf("fig8_experiment", a.seconds))
    finally:
        if base is not None:
            base.close()
    rss = peak_rss_mb("fig8_experiment", 30.0)
    ticks = tick_costs("fig8_experiment", 200)
    lookup, recompute = gain_costs(50)
    reduced = statistics.median(closed_loop_rtf("fig4_model_validation", 16.0)
                                for _ in range(a.repeats))
    res = {
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(),
                    "python": platform.python_version()},
        "drake": version("drake"), "package": __version__,
        "repeats": a.repeats, "seconds": a.seconds,
        "plant_only_realtime_factor": statistics.median(plant_rtf),
        "multibody_realtime_factor": statistics.median(loop_rtf),
        "closed_loop_over_plant_only": statistics.median(loop_rtf) / statistics.median(plant_rtf),
        "controller_tick_us": sum(ticks.get(n, 0.0) for n in CONTROLLER),
        **{f"tick_us_{n}": v for n, v in sorted(ticks.items())},
        "gain_lookup_us": lookup, "gain_recompute_us": recompute,
        "recompute_over_lookup": recompute / lookup,
        "reduced_realtime_factor": reduced,
        "recording_realtime_factor": statistics.median(rec_rtf),
        "recording_over_no_recording": statistics.median(rec_rtf) / statistics.median(loop_rtf),
        "peak_rss_mb": rss,
        "plant_only_s_per_sim_s": 1.0 / statistics.median(plant_rtf),
        "closed_loop_drake_s_per_sim_s": statistics.median(c for c, _ in split),
        "closed_loop_python_s_per_sim_s": statistics.median(p for _, p in split),
        "closed_loop_over_plant_only_without_python": (
            1.0 / statistics.median(plant_rtf)) / statistics.median(c for c, _ in split),
    }
    per_tick = 1e6 * s.preview.period / a.seconds  # [µs per tick] / [s per run]
    n_calls = statistics.median(py_calls) * per_tick / 1e6
    res.update({
        "walking_replay_realtime_factor": statistics.median(replay_rtf),
        "closed_loop_over_walking_replay": (statistics.median(loop_rtf)
                                            / statistics.median(replay_rtf)),
        "walking_replay_state_error": replay_error,
        **{f"tick_python_us_{n}": per_tick * statistics.median(run[n] for run in py_seconds)
           for n in sorted(py_seconds[0])},
        "tick_python_us_total": per_tick * statistics.median(sum(run.values())
                                                             for run in py_seconds),
        "tick_python_calls": n_calls,
        "tick_python_timer_us_per_call": 1e6 * inside,
        "tick_python_overhead_us": 1e6 * added * n_calls,
    })
    if base is not None:
        res["baseline_commit"] = base.commit
        res["multibody_realtime_factor_baseline"] = statistics.median(base_rtf)
        res["multibody_over_baseline"] = (statistics.median(loop_rtf)
                                          / statistics.median(base_rtf))
    return emit(res, a.out, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
