"""What a diagram factory returns: the diagram and named handles, one vocabulary."""

from __future__ import annotations

import dataclasses as dc
from collections.abc import Callable

from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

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
        loggers: one ``VectorLogSink`` per logged signal (control period), by
            series name (see :mod:`cartpush_drake.simulation`).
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
    loggers: dict[str, VectorLogSink]
    parts: dict = dc.field(default_factory=dict)


def add_loggers(builder: DiagramBuilder, signals: dict[str, OutputPort],
                period: float) -> dict[str, VectorLogSink]:
    """A ``LogVectorOutput`` at ``period`` [s] for each named port."""
    return {name: LogVectorOutput(port, builder, publish_period=period)
            for name, port in signals.items()}
