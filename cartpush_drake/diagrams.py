"""Diagram factories: the reduced model (the paper's Matlab study).

The multibody diagram (NAO + cart in a MultibodyPlant) is built by
:mod:`cartpush_drake.multibody`; both reuse the same ZmpReference,
PreviewController, GainScheduler, ForceObserver and MassEstimator classes.
"""

import dataclasses as dc

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from cartpush_drake.config import Scenario
from cartpush_drake.gait import FootstepPlan
from cartpush_drake.preview import GainTable
from cartpush_drake.systems.cart_lipm_plant import CartLipmPlant
from cartpush_drake.systems.force_observer import ForceObserver
from cartpush_drake.systems.gain_scheduler import GainScheduler
from cartpush_drake.systems.mass_estimator import MassEstimator
from cartpush_drake.systems.preview_controller import PreviewController
from cartpush_drake.systems.zmp_reference import ZmpReference


@dc.dataclass
class ControlStack:
    """The four systems of the paper plus the reference, as added to a builder."""

    plan: FootstepPlan
    table: GainTable
    reference: ZmpReference
    controller: PreviewController
    scheduler: GainScheduler
    observer: ForceObserver
    estimator: MassEstimator


def add_control_stack(
    builder: DiagramBuilder, scenario: Scenario, table: GainTable | None = None
) -> ControlStack:
    """Adds ZmpReference → PreviewController ← GainScheduler ← MassEstimator ←
    ForceObserver and wires them among themselves; the observer's measured
    inputs are left for the caller (reduced or multibody plant)."""
    T = scenario.preview.period
    plan = FootstepPlan(scenario.walk, scenario.duration)
    table = table or GainTable(scenario.preview)
    reference = builder.AddNamedSystem(
        "zmp_reference",
        ZmpReference(plan, T, scenario.preview.n_preview, scenario.duration),
    )
    controller = builder.AddNamedSystem(
        "preview_controller",
        PreviewController(scenario.preview, initial_com=plan.zmp_reference(0.0)),
    )
    scheduler = builder.AddNamedSystem(
        "gain_scheduler", GainScheduler(table, scenario.scheduler, T)
    )
    observer = builder.AddNamedSystem(
        "force_observer", ForceObserver(scenario.observer, T)
    )
    estimator = builder.AddNamedSystem(
        "mass_estimator",
        MassEstimator(scenario.estimator, plan.step_boundaries(), T),
    )
    builder.Connect(scheduler.zmp_offset_output, reference.zmp_offset_input)
    builder.Connect(reference.zmp_ref_window_output, controller.zmp_ref_window_input)
    builder.Connect(scheduler.gains_output, controller.gains_input)
    builder.Connect(observer.force_raw_output, estimator.force_estimate_input)
    builder.Connect(estimator.mass_estimate_output, scheduler.mass_estimate_input)
    builder.Connect(estimator.estimate_count_output, scheduler.estimate_count_input)
    return ControlStack(plan, table, reference, controller, scheduler, observer, estimator)


@dc.dataclass
class ReducedDiagram:
    """The built reduced diagram, its systems and its loggers (by signal name)."""

    diagram: Diagram
    stack: ControlStack
    plant: CartLipmPlant
    logs: dict[str, VectorLogSink]


def build_reduced_diagram(scenario: Scenario, table: GainTable | None = None) -> ReducedDiagram:
    """The paper's reduced study: the four systems on :class:`CartLipmPlant`.

    Every signal the metrics and plots need is logged at the control period.
    """
    builder = DiagramBuilder()
    stack = add_control_stack(builder, scenario, table)
    T = scenario.preview.period
    plant = builder.AddNamedSystem(
        "cart_lipm_plant",
        CartLipmPlant(
            scenario.reduced,
            load_mass=scenario.load.mass_kg,
            load_time=scenario.load.time,
            period=T,
            seed=scenario.random_seed,
        ),
    )
    builder.Connect(stack.controller.com_plan_output, plant.com_plan_input)
    obs = stack.observer
    builder.Connect(plant.zmp_measured_output, obs.zmp_measured_input)
    builder.Connect(plant.com_measured_output, obs.com_measured_input)
    builder.Connect(plant.com_acc_measured_output, obs.com_acc_measured_input)
    builder.Connect(plant.lever_arm_output, obs.lever_arm_input)
    builder.Connect(plant.com_acc_measured_output, stack.estimator.com_acc_measured_input)
    signals = {
        "zmp": plant.zmp_true_output,
        "zmp_measured": plant.zmp_measured_output,
        "zmp_ref": stack.reference.zmp_ref_output,
        "zmp_plan": stack.controller.zmp_plan_output,
        "com_plan": stack.controller.com_plan_output,
        "force_true": plant.push_force_true_output,
        "force_estimate": obs.force_estimate_output,
        "mass_true": plant.load_mass_true_output,
        "mass_estimate": stack.estimator.mass_estimate_output,
        "scheduled_mass": stack.scheduler.scheduled_mass_output,
        "trigger_time": stack.scheduler.trigger_time_output,
    }
    logs = {k: LogVectorOutput(p, builder, publish_period=T) for k, p in signals.items()}
    diagram = builder.Build()
    diagram.set_name("cartpush_reduced")
    return ReducedDiagram(diagram, stack, plant, logs)
