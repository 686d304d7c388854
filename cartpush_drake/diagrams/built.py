"""What a diagram factory returns: the diagram and named handles, one vocabulary."""

from __future__ import annotations

import dataclasses as dc
from collections.abc import Callable

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort
from pydrake.systems.primitives import LogVectorOutput, Multiplexer, VectorLogSink

from cartpush_drake.diagrams.control_stack import ControlStack, Measured
from cartpush_drake.gait import FootstepPlan
from cartpush_drake.scenario import Scenario

#: ``probes(builder, measured, stack) -> {name: port}``: extra signals to log
#: (e.g. a study's alternative observers, added to the builder by the probe).
Probes = Callable[[DiagramBuilder, Measured, ControlStack], dict[str, OutputPort]]


@dc.dataclass
class BuiltDiagram:
    """A built scenario diagram and its parts.

    Attributes:
        diagram: the Diagram.
        scenario: the scenario it was built from.
        model: ``"reduced"`` or ``"multibody"``.
        plan: the footstep plan.
        stack: the control stack's systems.
        measured: the sensor-side ports the stack reads.
        plant: the CartLipmPlant or the MultibodyPlant.
        log: the logged signals (control period), by series name (see
            :mod:`cartpush_drake.simulation`).
        parts: plant-specific handles (multibody: ``scene_graph``, ``nao``,
            ``cart``, ``monitor``, ``q0_nao``, ``X_WC0``, ``hand_height``, the
            sensor systems by role).
    """

    diagram: Diagram
    scenario: Scenario
    model: str
    plan: FootstepPlan
    stack: ControlStack
    measured: Measured
    plant: object
    log: SignalLog
    parts: dict = dc.field(default_factory=dict)


@dc.dataclass
class SignalLog:
    """Named signals logged together: one ``Multiplexer`` into one
    ``VectorLogSink`` (one periodic event in the diagram, however many
    signals), and where each signal sits in the logged vector.

    Attributes:
        sink: the logger.
        rows: each signal's rows of the logged vector, by name.
    """

    sink: VectorLogSink
    rows: dict[str, slice]

    def read(self, context) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """``(t, {name: (n, K) array})``: the samples logged in the root
        ``context``."""
        log = self.sink.FindLog(context)
        data = log.data()
        return log.sample_times().copy(), {k: data[r].copy() for k, r in self.rows.items()}


def add_loggers(builder: DiagramBuilder, signals: dict[str, OutputPort],
                period: float) -> SignalLog:
    """Logs the named vector ports every ``period`` [s] (a :class:`SignalLog`)."""
    sizes = [port.size() for port in signals.values()]
    mux = builder.AddNamedSystem("logged_signals", Multiplexer(sizes))
    rows, start = {}, 0
    for k, (name, port) in enumerate(signals.items()):
        builder.Connect(port, mux.get_input_port(k))
        rows[name] = slice(start, start + sizes[k])
        start += sizes[k]
    sink = LogVectorOutput(mux.get_output_port(), builder, publish_period=period)
    sink.set_name("signal_log")
    return SignalLog(sink, rows)
