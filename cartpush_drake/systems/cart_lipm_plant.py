"""CartLipmPlant: the reduced "truth" of the paper's Matlab study (§II-D, §III-C)."""


import dataclasses as dc
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from cartpush_drake.dynamics import GRAVITY, LeverArmConfig, push_force, zmp_x, zmp_y
from cartpush_drake.loads import LoadEvent, load_mass_at


@dc.dataclass
class CartLipmConfig:
    """Truth parameters of the reduced plant.

    Args:
        robot_mass: M_c [kg].
        com_height: Z_c [m].
        friction_coefficient: the cart's true rolling coefficient mu [-].
        lever_arm: where the push acts (default Z_c, the paper; or a value).
        cart_mass: the cart's own rolling mass, included in the push [kg]
            (0: the paper's form, only the load).
        slope_deg: floor slope, uphill in the walking direction [deg].
        zmp_noise: std of the "measured" ZMP noise per axis [m].
        com_noise: std of the "measured" CoM noise per axis [m].
        acc_noise: std of the "measured" CoM acceleration noise [m/s²].
        gravity: g [m/s²].
    """

    robot_mass: float = 5.305  # [kg]
    com_height: float = 0.26  # [m]
    friction_coefficient: float = 0.07  # [-]
    lever_arm: LeverArmConfig = dc.field(default_factory=LeverArmConfig)
    cart_mass: float = 0.0  # [kg]
    slope_deg: float = 0.0  # [deg]
    zmp_noise: float = 0.0  # [m]
    com_noise: float = 0.0  # [m]
    acc_noise: float = 0.0  # [m/s²]
    gravity: float = GRAVITY  # [m/s²]

    def validate(self) -> None:
        """Raise ValueError on truth parameters the plant cannot simulate."""
        if not (self.robot_mass > 0 and self.com_height > 0):
            raise ValueError("reduced: robot_mass, com_height > 0")
        if not (self.friction_coefficient >= 0 and self.cart_mass >= 0):
            raise ValueError("reduced: friction_coefficient, cart_mass >= 0")
        if not min(self.zmp_noise, self.com_noise, self.acc_noise) >= 0:
            raise ValueError("reduced: noise std >= 0")
        if not abs(self.slope_deg) < 45:
            raise ValueError("reduced.slope_deg must be within ±45°")
        self.lever_arm.validate("reduced.lever_arm")
        if self.lever_arm.source == "hand_height":
            raise ValueError("reduced.lever_arm.source must be com_height or value (no hands)")


class CartLipmPlant(LeafSystem):
    """The robot follows the planned CoM exactly; its ZMP comes from eq. (4)
    with the *true* load: the schedule ``load_events`` (or, without one, 0 kg
    before ``load_time`` and ``load_mass`` from then on).

    Memoryless: every output is a function of the ``com_plan`` input and the
    time (the plan is itself a zero-order hold at the control period). The
    "measured" outputs add seeded Gaussian noise; the noise of tick
    ``k = round(t/T)`` is drawn from ``numpy.random.default_rng((seed, k))``,
    so a run is reproducible and the system keeps no random state outside its
    Context.

    .. pydrake_system::

        name: CartLipmPlant
        input_ports:
        - com_plan
        output_ports:
        - zmp_true
        - zmp_measured
        - com_measured
        - com_acc_measured
        - lever_arm
        - push_force_true
        - load_mass_true

    Ports:
        com_plan: ``[x, ẋ, ẍ, y, ẏ, ÿ]`` the robot follows (m, m/s, m/s²).
        zmp_true: the true ZMP (x, y) [m], world frame.
        zmp_measured: ``zmp_true`` + noise [m].
        com_measured: CoM (x, y, z) + noise [m].
        com_acc_measured: CoM acceleration (x, y, z) + noise [m/s²].
        lever_arm: the height of the hands [m] (known exactly here).
        push_force_true: the true push (x, y) [N] (evaluation only).
        load_mass_true: the true load [kg] (evaluation only).
    """

    def __init__(
        self,
        config: CartLipmConfig,
        *,
        load_mass: float = 0.0,
        load_time: float = 0.0,
        load_events: list[LoadEvent] | None = None,
        period: float = 0.01,
        seed: int = 0,
    ):
        super().__init__()
        self._c = config
        if load_events is None:
            load_events = [LoadEvent(load_time, load_mass)] if load_mass > 0 else []
        self._events = list(load_events)
        self._period = period
        self._seed = int(seed)
        lever = config.lever_arm.height()
        self._lever = config.com_height if lever is None else lever
        self.com_plan_input = self.DeclareVectorInputPort("com_plan", 6)
        deps = {self.time_ticket(), self.com_plan_input.ticket()}
        # All outputs share one evaluation of the truth per (time, input).
        self._truth_cache = self.DeclareCacheEntry(
            description="truth",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make({}), calc=self._CalcTruth
            ),
            prerequisites_of_calc=deps,
        )
        for name, size in (
            ("zmp_true", 2), ("zmp_measured", 2), ("com_measured", 3),
            ("com_acc_measured", 3), ("push_force_true", 2), ("load_mass_true", 1),
        ):
            port = self.DeclareVectorOutputPort(
                name, size, self._make_calc(name), prerequisites_of_calc=deps
            )
            setattr(self, f"{name}_output", port)
        self.lever_arm_output = self.DeclareVectorOutputPort(
            "lever_arm", 1, lambda context, out: out.SetFromVector([self._lever])
        )

    def load_mass_at(self, t: float) -> float:
        """The true load at time ``t`` [kg] (:func:`cartpush_drake.loads.load_mass_at`)."""
        return load_mass_at(self._events, t)

    def truth(self, t: float, X) -> dict[str, np.ndarray]:
        """All outputs at time ``t`` for the CoM state ``X`` (see class doc)."""
        c = self._c
        m = self.load_mass_at(t)
        lever = c.lever_arm.height()
        slope = math.radians(c.slope_deg)
        zx = zmp_x(
            X[0], X[2], m_load=m, m_c=c.robot_mass, z_c=c.com_height,
            mu=c.friction_coefficient, g=c.gravity, lever_arm=lever,
            m_cart=c.cart_mass, slope_rad=slope,
        )
        zy = zmp_y(X[3], X[5], z_c=c.com_height, g=c.gravity)
        f = push_force(m, X[2], c.friction_coefficient, g=c.gravity,
                       m_cart=c.cart_mass, slope_rad=slope)
        k = int(round(t / self._period))
        n = np.random.default_rng((self._seed, k)).standard_normal(6)
        return {
            "zmp_true": np.array([zx, zy]),
            "zmp_measured": np.array([zx + c.zmp_noise * n[0], zy + c.zmp_noise * n[1]]),
            "com_measured": np.array(
                [X[0] + c.com_noise * n[2], X[3] + c.com_noise * n[3], c.com_height]
            ),
            "com_acc_measured": np.array(
                [X[2] + c.acc_noise * n[4], X[5] + c.acc_noise * n[5], 0.0]
            ),
            "push_force_true": np.array([f, 0.0]),
            "load_mass_true": np.array([m]),
        }

    def _CalcTruth(self, context, value):
        X = self.com_plan_input.Eval(context)
        value.set_value(self.truth(context.get_time(), X))

    def _make_calc(self, name: str):
        def calc(context, output):
            output.SetFromVector(self._truth_cache.Eval(context)[name])

        return calc
