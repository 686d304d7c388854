"""Shared test scaffolding (not a test module)."""

from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig

from cartpush_drake.robots import nao as N
from cartpush_drake.robots.cart import FloorConfig, add_floor


def nao_on_flat_ground(builder, time_step: float = 1e-3):
    """Adds a finalized discrete plant (SAP lagged, point contact) holding the
    NAO on flat ground to ``builder``; returns ``(plant, scene_graph, nao)``."""
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=time_step, discrete_contact_approximation="lagged",
                             contact_model="point"), builder)
    nao = N.add_nao(plant)
    add_floor(plant, FloorConfig())
    plant.Finalize()
    return plant, scene_graph, nao
