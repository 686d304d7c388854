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
#: The last commit before the speed work (the baseline of
#: ``multibody_realtime_factor``).
BASELINE = "8b9303e"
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
    base = Baseline(a.baseline) if a.baseline else None
    plant_rtf, loop_rtf, rec_rtf, base_rtf, split = [], [], [], [], []
    try:
        for _ in range(a.repeats):  # alternate, so that drifts hit all alike
            plant_rtf.append(plant_only_rtf(s, a.seconds))
            loop_rtf.append(closed_loop_rtf("fig8_experiment", a.seconds))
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
    if base is not None:
        res["baseline_commit"] = base.commit
        res["multibody_realtime_factor_baseline"] = statistics.median(base_rtf)
        res["multibody_over_baseline"] = (statistics.median(loop_rtf)
                                          / statistics.median(base_rtf))
    return emit(res, a.out, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
