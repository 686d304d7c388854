"""The ``robot:`` section of a scenario, what the robot believes about itself
and its world, and the one function that derives the systems' robot-side
copies from it (:func:`resolve_robot`).

A leaf below :mod:`cartpush_drake.scenario`: the functions read a scenario by
its attributes (``robot``, ``model``, ``floor``, ``cart``, ``reduced``, the
system sections) and never import it.
"""

from __future__ import annotations

import dataclasses as dc
import typing

from cartpush_drake.calibration import fitted_mu
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.yaml_schema import ScenarioError

#: A :class:`~cartpush_drake.scenario.Scenario` (not imported: this module is
#: below it).
Scenario = typing.Any


@dc.dataclass
class RobotModelConfig:
    """What the robot believes about itself and its world: the one source of
    the robot-side copies in the systems' configs (:func:`resolve_robot`).

    Args:
        mass_kg: the robot's mass in the preview model, the observer and the
            fault detector [kg] (the NAO's :data:`~cartpush_drake.robots.nao.TOTAL_MASS`
            to the gram).
        com_height_m: the CoM height of the cart-table preview model and of the
            observer's moment balance [m].
        control_period_s: the control period of the preview controller, the
            observer, the scheduler and the estimator [s].
        mu: the rolling coefficient of the cart the controller and the
            estimator believe [-] (the flat floor's 0.07); replaced by the fit
            of ``mu_file`` when one is named.
        mu_file: an ``identify_mu.json`` of ``cartpush-drake study
            identify-mu`` (relative to the scenario file): mu is its fit, as a
            user does on a new floor (an ``estimator.calibration_file`` still
            brings its own mu for the estimator).
        mu_floor: the floor entry of ``mu_file`` (default ``floor.kind``).
        slope_deg: the uniform slope the robot plans with [deg]; null: the
            floor's, known when planned (``floor.slope_deg`` on a multibody
            ``incline`` floor, else 0: a ``slope`` ramp leaves the robot level).
        cart_mass_kg: the cart's own rolling mass the robot believes [kg];
            null: the cart model's ``own_mass`` (multibody) or
            ``reduced.cart_mass`` (reduced).
        floor_map: the robot is given the floor's patches (``floor.patches``:
            their rectangles and coefficients, a map of the floor as a user
            would give it; mu off them); false: it believes ``mu``
            everywhere.
    """

    mass_kg: float = round(nao_model.TOTAL_MASS, 3)  # [kg]
    com_height_m: float = 0.26  # [m]
    control_period_s: float = 0.01  # [s]
    mu: float = 0.07  # [-]
    mu_file: str = ""
    mu_floor: str = ""
    slope_deg: typing.Optional[float] = None  # [deg]  # noqa: UP045 (yaml_load_typed)
    cart_mass_kg: typing.Optional[float] = None  # [kg]  # noqa: UP045
    floor_map: bool = True

    def validate(self) -> None:
        """Raise ValueError on a belief the controller cannot use."""
        if not (self.mass_kg > 0 and self.com_height_m > 0 and self.control_period_s > 0):
            raise ValueError("robot: mass_kg, com_height_m, control_period_s > 0 needed")
        if not self.mu >= 0:
            raise ValueError(f"robot.mu must be >= 0, got {self.mu}")
        if self.slope_deg is not None and not abs(self.slope_deg) < 30:
            raise ValueError("robot.slope_deg must be within ±30°")
        if self.cart_mass_kg is not None and not self.cart_mass_kg >= 0:
            raise ValueError("robot.cart_mass_kg must be >= 0")


#: The robot-side copies in the systems' configs, each derived from one
#: ``robot.`` key by :func:`resolve_robot` (a scenario file may not set them).
DERIVED_KEYS = {
    "preview.robot_mass": "robot.mass_kg", "observer.robot_mass": "robot.mass_kg",
    "preview.com_height": "robot.com_height_m", "observer.com_height": "robot.com_height_m",
    "preview.period": "robot.control_period_s",
    "preview.friction_coefficient": "robot.mu", "estimator.friction_coefficient": "robot.mu",
    "observer.slope_deg": "robot.slope_deg", "scheduler.slope_deg": "robot.slope_deg",
    "estimator.slope_deg": "robot.slope_deg", "scheduler.cart_mass_kg": "robot.cart_mass_kg",
}


def robot_mu(scenario: Scenario) -> float:
    """The rolling coefficient the robot believes: ``robot.mu``, or the fit of
    ``robot.mu_file`` for ``robot.mu_floor`` (default ``floor.kind``).

    Raises:
        ScenarioError: the file has no such fit (one line).
    """
    r = scenario.robot
    if not r.mu_file:
        return r.mu
    try:
        return fitted_mu(r.mu_file, r.mu_floor or scenario.floor.kind)
    except ValueError as e:
        raise ScenarioError(f"robot.mu_file: {e}") from None


def robot_slope_deg(scenario: Scenario) -> float:
    """The uniform slope the robot plans with [deg]: ``robot.slope_deg``, or
    by default ``floor.slope_deg`` on a multibody ``incline`` floor, else 0 (a
    ``slope`` ramp leaves the robot on level ground)."""
    if scenario.robot.slope_deg is not None:
        return float(scenario.robot.slope_deg)
    fl = scenario.floor
    return float(fl.slope_deg) if scenario.model == "multibody" and fl.kind == "incline" \
        else 0.0


def robot_floor_patches(scenario: Scenario) -> tuple:
    """The floor patches the robot is given (``floor.patches`` as the user
    wrote them when ``robot.floor_map``, else none)."""
    return tuple(scenario.floor.patches) if scenario.robot.floor_map else ()


def robot_cart_mass(scenario: Scenario) -> float:
    """The cart's own rolling mass the robot believes [kg]: ``robot.cart_mass_kg``,
    or by default the cart model's (multibody) or the reduced plant's."""
    if scenario.robot.cart_mass_kg is not None:
        return float(scenario.robot.cart_mass_kg)
    return float(scenario.cart.own_mass if scenario.model == "multibody"
                 else scenario.reduced.cart_mass)


def derived_values(scenario: Scenario) -> dict[str, float]:
    """The value of each of :data:`DERIVED_KEYS` that ``scenario.robot`` gives
    (``scheduler.cart_mass_kg`` is the cart's mass in the slope term of the ZMP
    offset: 0 when the robot plans no slope)."""
    r = scenario.robot
    slope = robot_slope_deg(scenario)
    by_robot_key = {"robot.mass_kg": r.mass_kg, "robot.com_height_m": r.com_height_m,
                    "robot.control_period_s": r.control_period_s, "robot.mu": robot_mu(scenario),
                    "robot.slope_deg": slope, "robot.cart_mass_kg": robot_cart_mass(scenario)}
    values = {key: by_robot_key[robot_key] for key, robot_key in DERIVED_KEYS.items()}
    if slope == 0.0:  # the scheduler's cart mass is its weight along a slope: none
        values["scheduler.cart_mass_kg"] = 0.0
    return values


def resolve_robot(scenario: Scenario) -> Scenario:
    """``scenario`` with every robot-side copy (:data:`DERIVED_KEYS`) set from
    ``scenario.robot``: the one place they are derived. :func:`parse_scenario`
    calls it, and so does :func:`~cartpush_drake.diagrams.make_diagram` for a
    scenario built in Python (a copy set by hand there is overwritten: set the
    ``robot.`` key). Returns a new scenario; ``scenario`` is not changed."""
    values = derived_values(scenario)
    sections = {}
    for key, value in values.items():
        section, field = key.split(".")
        sections.setdefault(section, {})[field] = value
    return dc.replace(scenario, **{name: dc.replace(getattr(scenario, name), **fields)
                                   for name, fields in sections.items()})


def derived_key_error(tree, scenario: Scenario) -> str | None:
    """``x.y is derived from robot.z ...`` for the first key of :data:`DERIVED_KEYS`
    the YAML tree ``tree`` sets to a value other than the one ``scenario.robot``
    gives (a resolved dump, which repeats the derived values, loads again)."""
    if not isinstance(tree, dict):
        return None
    values = None
    for key, robot_key in DERIVED_KEYS.items():
        section, field = key.split(".")
        sub = tree.get(section)
        if isinstance(sub, dict) and field in sub:
            values = values or derived_values(scenario)
            if sub[field] != values[key]:
                return (f"{key} is derived from {robot_key}: set {robot_key} instead "
                        f"(got {sub[field]!r}, {robot_key} gives {values[key]!r})")
    return None
