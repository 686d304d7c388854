"""The scenario tree: typed dataclasses loaded with Drake's ``yaml_load_typed``.

A scenario is one YAML file in ``diagrams/``; every key is optional and falls
back to the documented default, unknown keys and wrong types are errors. Units
are SI (m, s, kg, N) unless a field name says otherwise (``_deg``).

This module is a leaf of the package: it imports only the config dataclasses
of the systems, the robot models and the maths, never a diagram factory or
the runner. :meth:`Scenario.validate` is the one validation entry point.
"""


import dataclasses as dc
import math
import typing
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.calibration import fitted_mu, read_calibration
from cartpush_drake.gait import WalkConfig
from cartpush_drake.loads import LoadEvent, validate_schedule
from cartpush_drake.presets import apply_presets, profile_sections
from cartpush_drake.preview import PreviewConfig
from cartpush_drake.realism import PlantConfig, SensorsConfig
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.cart import CartConfig
from cartpush_drake.robots.floor import FLOOR_KINDS, FloorConfig
from cartpush_drake.systems.cart_lipm_plant import CartLipmConfig
from cartpush_drake.systems.force_observer import ForceObserverConfig
from cartpush_drake.systems.gain_scheduler import SchedulerConfig
from cartpush_drake.systems.mass_estimator import MassEstimatorConfig
from cartpush_drake.systems.walking_ik import WalkingIKConfig
from cartpush_drake.yaml_schema import resolve_annotations, type_error, unknown_key, yaml_tree


class ScenarioError(ValueError):
    """A scenario that cannot be loaded or run; its message is one line."""


#: Longest simulated time [s] and most load events a scenario may ask for
#: without ``allow_long`` (the CLI's ``--long-run``): a typo must not start a
#: run of days.
MAX_DURATION_S = 600.0
MAX_LOAD_EVENTS = 100


@dc.dataclass
class MultibodyConfig(WalkingIKConfig):
    """Settings of the multibody NAO + cart simulation (plain types for YAML).

    The walking-pattern fields (torso height, CoM iterations, the arm pose
    ``shoulder_pitch`` …, ``hands_follow_com``, the FDC gains) are inherited
    from :class:`~cartpush_drake.systems.walking_ik.WalkingIKConfig` and
    documented there (with the elbows bent 0.7 rad, ShoulderPitch 0.95 puts
    the hands 0.249 m high, 1.2 0.229 m).

    Args:
        plant: Drake's plant settings, as ``AddMultibodyPlant`` reads them
            (``time_step``: the plant step [s], 2 ms; point contact with the
            lagged discrete approximation).
        kp: PD stiffness of all non-ankle joints [N·m/rad].
        kd: PD damping of all non-ankle joints [N·m·s/rad].
        ankle_kp: PD stiffness of the ankle pitch/roll joints [N·m/rad].
        ankle_kd: PD damping of the ankle joints [N·m·s/rad].
        foot_friction: Coulomb friction of the sole spheres [-].
        with_cart: add the cart and hold its handle (False: walk alone).
        rolling_omega_eps: tanh regularisation of the wheel drag [rad/s].
        fall_height: the run stops as fallen when the torso origin is lower
            than this above the floor [m].
        fall_tilt_deg: ...or the torso tilts more than this [deg].
        shove_time: start of a horizontal shove on the torso [s] (< 0: none).
        shove_duration: its duration [s].
        shove_force: its force (x, y) in world [N].
        backlash_compensation_rad: the walking controller's estimate of the
            legs' gearbox play, compensated by a dead-band inverse
            (:class:`~cartpush_drake.systems.backlash_compensation.BacklashCompensation`)
            [rad] (0: none; the arms push on one gear flank and get none).
    """

    plant: MultibodyPlantConfig = dc.field(default_factory=lambda: MultibodyPlantConfig(
        time_step=0.002, contact_model="point", discrete_contact_approximation="lagged"))
    kp: float = 1000.0  # [N·m/rad]
    kd: float = 6.3  # [N·m·s/rad]
    ankle_kp: float = 300.0  # [N·m/rad]
    ankle_kd: float = 3.0  # [N·m·s/rad]
    foot_friction: float = 1.0  # [-]
    with_cart: bool = True
    rolling_omega_eps: float = 0.05  # [rad/s]
    fall_height: float = 0.2  # [m]
    fall_tilt_deg: float = 30.0  # [deg]
    shove_time: float = -1.0  # [s]
    shove_duration: float = 0.1  # [s]
    shove_force: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])  # [N]
    backlash_compensation_rad: float = 0.0  # [rad]

    def validate(self) -> None:
        """Raise ValueError on a setting that cannot work."""
        step = self.plant.time_step
        if not 0.0 < step <= 0.005:
            raise ValueError(f"multibody.plant.time_step must be in (0, 5 ms], got {step}")
        if min(self.kp, self.kd, self.ankle_kp, self.ankle_kd) <= 0.0:
            raise ValueError("multibody PD gains must be > 0")
        if self.com_iterations < 0 or self.fdc_gain < 0 or self.fdc_leak <= 0:
            raise ValueError("com_iterations >= 0, fdc_gain >= 0 and fdc_leak > 0 needed")
        if not 0.0 <= self.backlash_compensation_rad <= 0.1:
            raise ValueError("multibody.backlash_compensation_rad must be in [0, 0.1] rad")
        if len(self.shove_force) != 2:
            raise ValueError("multibody.shove_force needs 2 values (x, y) [N]")

    def __eq__(self, other) -> bool:
        """Field by field; Drake's ``MultibodyPlantConfig`` by its values."""
        if type(other) is not type(self):
            return NotImplemented
        return all(repr(getattr(self, f.name)) == repr(getattr(other, f.name))
                   if f.name == "plant" else getattr(self, f.name) == getattr(other, f.name)
                   for f in dc.fields(self))

    __hash__ = None

    def __getstate__(self) -> dict:
        """Pickle support (the sweep's workers): Drake's ``MultibodyPlantConfig``
        does not pickle, its fields do."""
        state = dict(self.__dict__)
        state["plant"] = {f.name: getattr(self.plant, f.name)
                          for f in MultibodyPlantConfig.__fields__}
        return state

    def __setstate__(self, state: dict) -> None:
        """The inverse of :meth:`__getstate__`."""
        state = dict(state)
        state["plant"] = MultibodyPlantConfig(**state["plant"])
        self.__dict__.update(state)

    def walking_ik_config(self) -> WalkingIKConfig:
        """The :class:`WalkingIKConfig` part of these settings."""
        return WalkingIKConfig(**{f.name: getattr(self, f.name)
                                  for f in dc.fields(WalkingIKConfig)})


@dc.dataclass
class LoadConfig:
    """The unknown load on the cart: one load (``mass_kg`` at ``time``) or a
    schedule of ``events``.

    Args:
        mass_kg: the load [kg] (0: the cart stays empty); ignored with ``events``.
        time: when it is put on the cart [s]; ignored with ``events``.
        events: the schedule (:class:`~cartpush_drake.loads.LoadEvent`: each
            gives the total mass on the cart from its time on, at once, ramped
            or dropped); empty: the single load above.
    """

    mass_kg: float = 0.0  # [kg]
    time: float = 4.0  # [s]
    events: list[LoadEvent] = dc.field(default_factory=list)

    def schedule(self) -> list[LoadEvent]:
        """The load events of the run, in time order."""
        if self.events:
            return list(self.events)
        return [LoadEvent(self.time, self.mass_kg)] if self.mass_kg > 0 else []

    def validate(self) -> None:
        """Raise ValueError on a load that cannot be put on the cart."""
        if self.mass_kg < 0:
            raise ValueError(f"load.mass_kg must be >= 0, got {self.mass_kg}")
        if self.time < 0:
            raise ValueError(f"load.time must be >= 0 s, got {self.time}")
        validate_schedule(self.events)

    def first(self) -> LoadEvent:
        """The first event (the single load; ``mass_kg`` 0 when there is none)."""
        events = self.schedule()
        return events[0] if events else LoadEvent(self.time, 0.0)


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
    """

    mass_kg: float = round(nao_model.TOTAL_MASS, 3)  # [kg]
    com_height_m: float = 0.26  # [m]
    control_period_s: float = 0.01  # [s]
    mu: float = 0.07  # [-]
    mu_file: str = ""
    mu_floor: str = ""
    slope_deg: typing.Optional[float] = None  # [deg]  # noqa: UP045 (yaml_load_typed)
    cart_mass_kg: typing.Optional[float] = None  # [kg]  # noqa: UP045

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


def _profile_field(name: str):
    return dc.field(default_factory=lambda: profile_sections("default")[name])


@dc.dataclass
class Scenario:
    """One simulation: the model, the walk, the load and the four systems.

    The defaults are what a user of the real robot gets: the multibody model,
    the NAO's realistic sensors (the ``nao`` preset), the ``default`` profile
    of the robot-side systems (:func:`cartpush_drake.presets.default_profile`),
    3 cm steps with the ZMP reference 15 mm ahead of the ankle.

    Args:
        name: a short name (defaults to the file's stem).
        description: one line for humans.
        profile: the robot-side profile under the file's own keys: "default"
            or "paper" (the paper's reproduction, Fig. 4–8)
            (:data:`cartpush_drake.presets.PROFILES`).
        model: "multibody" (full physics: NAO + cart in a MultibodyPlant) or
            "reduced" (the paper's Matlab study: CartLipmPlant).
        duration: simulated time [s].
        random_seed: seed of every noise source (same seed, same run).
        robot: what the robot believes about itself and its world (mass, CoM
            height, control period, mu, slope, cart mass); the copies in
            ``preview``, ``observer``, ``estimator`` and ``scheduler`` are
            derived from it (:data:`DERIVED_KEYS`).
        load: the load and when it arrives.
        walk: the gait.
        preview: the preview controller and its gain table.
        scheduler: when and how the controller accounts for the load.
        observer: the force observer.
        estimator: the mass estimator.
        reduced: the truth parameters of the reduced plant.
        multibody: the full-physics settings (plant step, PD gains, arm pose,
            stabiliser, fall detection, shove).
        cart: the cart (multibody).
        floor: the floor: flat, carpet, slope (a ramp ahead) or incline (a
            uniform slope under robot and cart: tilted gravity), and its
            rolling coefficient (multibody).
        sensors: the FSR and IMU models (multibody).
        plant: how the simulated world differs from the controller's model
            (multibody; everything off by default, ``preset: realistic``).
    """

    name: str = ""
    description: str = ""
    profile: str = "default"
    model: str = "multibody"
    duration: float = 16.0  # [s]
    random_seed: int = 0
    robot: RobotModelConfig = dc.field(default_factory=RobotModelConfig)
    load: LoadConfig = dc.field(default_factory=LoadConfig)
    walk: WalkConfig = dc.field(
        default_factory=lambda: WalkConfig(step_length=0.03, zmp_forward_offset=0.015))
    preview: PreviewConfig = _profile_field("preview")
    scheduler: SchedulerConfig = _profile_field("scheduler")
    observer: ForceObserverConfig = _profile_field("observer")
    estimator: MassEstimatorConfig = _profile_field("estimator")
    reduced: CartLipmConfig = dc.field(default_factory=CartLipmConfig)
    multibody: MultibodyConfig = dc.field(default_factory=MultibodyConfig)
    cart: CartConfig = dc.field(default_factory=CartConfig)
    floor: FloorConfig = dc.field(default_factory=FloorConfig)
    sensors: SensorsConfig = _profile_field("sensors")
    plant: PlantConfig = dc.field(default_factory=PlantConfig)

    @classmethod
    def for_profile(cls, profile: str) -> "Scenario":
        """The default scenario with the robot-side sections of ``profile``.

        Raises:
            ScenarioError: an unknown profile (one line naming the known ones).
        """
        try:
            sections = profile_sections(profile)
        except ValueError as e:
            raise ScenarioError(str(e)) from None
        return cls(profile=profile, **sections)

    def validate(self, allow_long: bool = False) -> None:
        """Raise :class:`ScenarioError` on values that cannot be simulated (or,
        without ``allow_long``, beyond :data:`MAX_DURATION_S` and
        :data:`MAX_LOAD_EVENTS`). Each section checks itself; this checks what
        crosses sections (the model against the sections, the run's limits,
        the plant against the sensors)."""
        try:
            self._validate_sections()
            _check(allow_long or self.duration <= MAX_DURATION_S,
                   f"duration {self.duration:g} s is over {MAX_DURATION_S:g} s; pass "
                   "--long-run (allow_long=True) if you mean it")
            _check(allow_long or len(self.load.events) <= MAX_LOAD_EVENTS,
                   f"load.events: {len(self.load.events)} events is over "
                   f"{MAX_LOAD_EVENTS}; pass --long-run (allow_long=True) if you mean it")
            _check(self.model in ("reduced", "multibody"),
                   f"model must be 'reduced' or 'multibody', got {self.model!r}")
            _check(self.duration > 0, f"duration must be > 0 s, got {self.duration}")
            multibody = self.model == "multibody"
            _check(multibody or self.profile != "default",
                   "model: reduced needs profile: paper (the default profile's robot side "
                   "reads the multibody robot's sensors)")
            _check(not any(e.drop for e in self.load.events) or multibody,
                   "load.events: a drop needs model: multibody")
            _check(self.preview.lever_arm.source != "hand_height" or multibody,
                   "preview.lever_arm.source: hand_height needs model: multibody")
            _check(0 < self.multibody.plant.time_step <= self.preview.period,
                   "multibody.plant.time_step must be in (0, robot.control_period_s]")
            _check(self.floor.kind != "incline" or multibody,
                   "floor.kind: incline needs model: multibody (reduced: reduced.slope_deg)")
            _check(self.observer.vertical_load == "model" or multibody,
                   "observer.vertical_load: measured needs model: multibody (the FSRs)")
            _check(not self.estimator.rolling_gate or multibody,
                   "estimator.rolling_gate needs model: multibody (leg odometry, encoders)")
            _check(multibody or not (self.sensors.faults or self.sensors.fault_detection),
                   "sensors.faults and sensors.fault_detection need model: multibody")
            _check(multibody or self.plant == PlantConfig(),
                   "plant: the realism terms need model: multibody")
            for name, value in _floats(self):
                _check(not math.isnan(value), f"{name} must be a number, got {value}")
        except ValueError as e:
            raise ScenarioError(str(e)) from None

    def _validate_sections(self) -> None:
        """The checks of one section each (the sections of the systems and the
        robot models that have no ``validate`` of their own are checked here)."""
        self.robot.validate()
        self.load.validate()
        w = self.walk
        _check(0 < w.double_support < w.step_period,
               "walk: need 0 < double_support < step_period")
        _check(w.step_length >= 0 and w.foot_width > 0 and w.initial_stand >= 0,
               "walk: step_length >= 0, foot_width > 0, initial_stand >= 0 needed")
        p = self.preview
        _check(p.period > 0 and p.horizon >= p.period, "preview: period > 0, horizon >= period")
        _check(p.com_height > 0 and p.robot_mass > 0, "preview: com_height, robot_mass > 0")
        _check(p.R > 0 and p.Qe > 0 and p.Qx >= 0, "preview: R > 0, Qe > 0, Qx >= 0")
        _check(p.friction_coefficient >= 0, "preview.friction_coefficient must be >= 0")
        p.lever_arm.validate("preview.lever_arm")
        r = self.reduced
        _check(r.robot_mass > 0 and r.com_height > 0, "reduced: robot_mass, com_height > 0")
        _check(r.friction_coefficient >= 0 and r.cart_mass >= 0,
               "reduced: friction_coefficient, cart_mass >= 0")
        _check(min(r.zmp_noise, r.com_noise, r.acc_noise) >= 0, "reduced: noise std >= 0")
        _check(abs(r.slope_deg) < 45, "reduced.slope_deg must be within ±45°")
        r.lever_arm.validate("reduced.lever_arm")
        _check(r.lever_arm.source != "hand_height",
               "reduced.lever_arm.source must be com_height or value (no hands)")
        _check(self.floor.kind in FLOOR_KINDS,
               f"floor.kind must be {'|'.join(FLOOR_KINDS)}, got {self.floor.kind!r}")
        fl = self.floor
        _check(fl.rolling_coefficient >= 0 and fl.carpet_rolling_coefficient >= 0
               and fl.friction > 0, "floor: rolling coefficients >= 0, friction > 0")
        _check(abs(fl.slope_deg) < 30, "floor.slope_deg must be within ±30°")
        c = self.cart
        _check(c.chassis_mass > 0 and c.load_mass >= 0,
               "cart.chassis_mass > 0 and cart.load_mass >= 0 needed")
        _check(min(c.wheel_mass, c.wheel_radius, c.wheelbase, c.track) > 0,
               "cart: wheel_mass, wheel_radius, wheelbase, track > 0")
        self.multibody.validate()
        self.scheduler.validate()
        self.observer.validate()
        self.estimator.validate()
        if self.estimator.calibration_file:
            read_calibration(self.estimator.calibration_file)
        self.sensors.validate()
        self.plant.validate()


def _check(ok: bool, message: str) -> None:
    if not ok:
        raise ScenarioError(message)


def _floats(obj, prefix=""):
    for f in dc.fields(obj):
        v = getattr(obj, f.name)
        if dc.is_dataclass(v):
            yield from _floats(v, prefix + f.name + ".")
        elif isinstance(v, list):
            for i, item in enumerate(v):
                if dc.is_dataclass(item):
                    yield from _floats(item, f"{prefix}{f.name}[{i}].")
        elif isinstance(v, float):
            yield prefix + f.name, v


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


def scenario_path(name_or_path: str | Path) -> Path:
    """The file of a scenario given by path, or by the name of a bundled one
    (``fig8_experiment``, ``fig8_experiment.yaml`` or ``events/two_loads`` in
    ``diagrams/``).

    Raises:
        ScenarioError: neither a file nor a bundled scenario's name.
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    bundled = DIAGRAMS_DIR / (path if path.suffix == ".yaml" else path.with_suffix(".yaml"))
    if not path.is_absolute() and bundled.is_file():
        return bundled
    raise ScenarioError(f"scenario file not found: {path} (nor a bundled scenario of that "
                        "name; `ls diagrams/`)")


#: The folder of ``diagrams/`` that holds bases only (named with ``base:``,
#: not runnable scenarios of their own).
BASES_DIR = "base"


def bundled_scenarios() -> list[Path]:
    """The runnable bundled scenario files: every ``diagrams/**/*.yaml`` but
    the bases of ``diagrams/base/``, sorted."""
    return sorted(p for p in DIAGRAMS_DIR.rglob("*.yaml")
                  if p.relative_to(DIAGRAMS_DIR).parts[0] != BASES_DIR)


def _read(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except OSError as e:
        raise ScenarioError(f"cannot read {path}: {e.strerror}") from None
    except UnicodeDecodeError as e:
        raise ScenarioError(f"{path}: not UTF-8 text (byte {e.start})") from None


def load_scenario(path: str | Path, allow_long: bool = False) -> Scenario:
    """Load and validate a scenario file (a path, or a bundled scenario's name).

    Raises:
        ScenarioError: missing file, bad YAML, an unknown key, a wrong type
            or an invalid value; the message is a single line.
    """
    path = scenario_path(path)
    scenario = parse_scenario(_read(path), source=str(path), base_dir=path.parent,
                              allow_long=allow_long)
    if not scenario.name:
        scenario.name = path.stem
    return scenario


#: The key of a scenario file that names its base (not a :class:`Scenario` field).
BASE_KEY = "base"


def base_path(name: str, base_dir: Path | None, source: str) -> Path:
    """The file a ``base: NAME`` names: a path relative to the naming file's
    folder (``.yaml`` may be left out), else a bundled scenario's name.

    Raises:
        ScenarioError: neither exists (one line).
    """
    if not isinstance(name, str) or not name:
        raise ScenarioError(f"{source}: base: expected a scenario name or path, got {name!r}")
    try:
        if base_dir is not None:
            for candidate in (base_dir / name, base_dir / f"{name}.yaml"):
                if candidate.is_file():
                    return candidate.resolve()
        return scenario_path(name).resolve()
    except (ScenarioError, ValueError, OSError):
        raise ScenarioError(f"{source}: base {name!r} not found (a path relative to the "
                            "file, or a bundled scenario's name)") from None


def _chain(text: str, source: str, base_dir: Path | None, seen: tuple[str, ...]) -> list:
    """The YAML trees of a scenario and its bases, the deepest base first, as
    ``(tree, source, base_dir)``; relative file names made absolute."""
    tree = yaml_tree(text, source, ScenarioError)
    if tree is None:
        tree = {}
    if not isinstance(tree, dict):
        raise ScenarioError(f"{source}: a scenario file is a mapping of keys")
    _absolute_files(tree, base_dir)
    chain = []
    if BASE_KEY in tree:
        path = base_path(tree.pop(BASE_KEY), base_dir, source)
        if str(path) in seen:
            raise ScenarioError(f"{source}: base cycle: "
                                f"{' -> '.join(Path(p).name for p in (*seen, str(path)))}")
        chain = _chain(_read(path), str(path), path.parent, (*seen, str(path)))
    return [*chain, (tree, source, base_dir)]


def _absolute_files(tree: dict, base_dir: Path | None) -> None:
    """Make the file names of ``tree`` relative to ``base_dir`` absolute."""
    if base_dir is None:
        return
    for section, key in (("estimator", "calibration_file"), ("robot", "mu_file")):
        sub = tree.get(section)
        if isinstance(sub, dict) and isinstance(sub.get(key), str) and sub[key] \
                and not Path(sub[key]).is_absolute():
            sub[key] = str((base_dir / sub[key]).resolve())


def parse_scenario(text: str, source: str = "<string>", base_dir: Path | None = None,
                   allow_long: bool = False) -> Scenario:
    """Parse scenario YAML text (see :func:`load_scenario`); relative file
    names in it (``estimator.calibration_file``, ``robot.mu_file``, ``base``)
    are relative to ``base_dir`` (default: the working directory).

    Resolution: the profile's scenario (:meth:`Scenario.for_profile`, the
    last ``profile:`` of the base chain, else ``default``), then each file of
    the chain from the deepest ``base:`` up: its sections' ``preset:``
    substituted (:func:`cartpush_drake.presets.apply_presets`), then its own
    keys on top (``yaml_load_typed(defaults=...)``: a list replaces the
    default's as a whole); finally the robot-side copies derived from
    ``robot`` (:func:`resolve_robot`).
    """
    import yaml

    resolve_annotations(Scenario)
    chain = _chain(text, source, base_dir, ())
    profile = next((t["profile"] for t, _, _ in reversed(chain) if "profile" in t), "default")
    if not isinstance(profile, str):
        raise ScenarioError(f"{source}: profile: expected a string, got {profile!r}")
    try:
        scenario = Scenario.for_profile(profile)
    except ScenarioError as e:
        raise ScenarioError(f"{source}: {e}") from None
    for tree, src, _ in chain:
        try:
            scenario, rest = apply_presets(scenario, tree)
        except ValueError as e:
            raise ScenarioError(f"{src}: {e}") from None
        try:
            scenario = yaml_load_typed(schema=Scenario, data=yaml.safe_dump(rest),
                                       defaults=scenario)
        except Exception as e:  # yaml_load_typed raises RuntimeError/ValueError/YAMLError
            msg = (unknown_key(rest, Scenario) or type_error(rest, Scenario)
                   or " ".join(str(e).split()) or type(e).__name__)
            raise ScenarioError(f"{src}: {msg}") from None
    try:
        resolved = resolve_robot(scenario)
    except ScenarioError as e:
        raise ScenarioError(f"{source}: {e}") from None
    for tree, src, _ in chain:
        if msg := derived_key_error(tree, resolved):
            raise ScenarioError(f"{src}: {msg}")
    resolved.validate(allow_long)
    for event in resolved.load.schedule():
        if event.time >= resolved.duration:
            raise ScenarioError(f"{source}: a load at {event.time:g} s is at or after the end "
                                f"of the run (duration {resolved.duration:g} s)")
    return resolved
