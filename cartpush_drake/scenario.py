"""The scenario tree: typed dataclasses loaded with Drake's ``yaml_load_typed``.

A scenario is one YAML file in ``diagrams/``; every key is optional and falls
back to the documented default, unknown keys and wrong types are errors. Units
are SI (m, s, kg, N) unless a field name says otherwise (``_deg``).

Composition: a file may name a ``base:`` (a bundled scenario or a path
relative to it) and, in a section, a typed ``preset:``
(:mod:`cartpush_drake.presets`); the top-level ``profile:`` gives the
robot-side sections their defaults; the ``robot:`` section
(:mod:`cartpush_drake.robot_side`) is the one source of the systems'
robot-side copies. See :func:`parse_scenario` for the order.

This module is a leaf of the package: it imports only the config dataclasses
of the systems, the robot models and the maths, never a diagram factory or
the runner. :meth:`Scenario.validate` is the one validation entry point.
"""


import dataclasses as dc
import math
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.calibration import read_calibration
from cartpush_drake.gait import WalkConfig
from cartpush_drake.loads import LoadConfig
from cartpush_drake.presets import apply_presets, profile_sections
from cartpush_drake.preview import PreviewConfig
from cartpush_drake.realism import PlantConfig, SensorsConfig
from cartpush_drake.robot_side import (
    DERIVED_KEYS,
    RobotModelConfig,
    derived_key_error,
    derived_values,
    resolve_robot,
    robot_cart_mass,
    robot_floor_patches,
    robot_mu,
    robot_slope_deg,
)
from cartpush_drake.robots.cart import CartConfig
from cartpush_drake.robots.floor import FloorConfig
from cartpush_drake.routes import RouteConfig
from cartpush_drake.sections import MultibodyConfig
from cartpush_drake.systems.cart_lipm_plant import CartLipmConfig
from cartpush_drake.systems.force_observer import ForceObserverConfig
from cartpush_drake.systems.gain_scheduler import SchedulerConfig
from cartpush_drake.systems.gait_adapter import GaitAdapterConfig
from cartpush_drake.systems.mass_estimator import MassEstimatorConfig
from cartpush_drake.systems.zmp_trim import ZmpTrimConfig
from cartpush_drake.yaml_schema import (
    ScenarioError,
    read_text_file,
    resolve_annotations,
    type_error,
    unknown_key,
    yaml_tree,
)

#: Re-exported: the scenario's sections and the robot-side derivation live in
#: their own modules and are part of this module's interface.
__all__ = [
    "DERIVED_KEYS", "MAX_DURATION_S", "MAX_LOAD_EVENTS", "LoadConfig", "MultibodyConfig",
    "PlantConfig", "RobotModelConfig", "Scenario", "ScenarioError", "SensorsConfig",
    "bundled_scenarios", "derived_key_error", "derived_values", "load_scenario",
    "parse_scenario", "resolve_robot", "robot_cart_mass", "robot_floor_patches", "robot_mu",
    "robot_slope_deg",
    "scenario_path",
]


#: Longest simulated time [s] and most load events a scenario may ask for
#: without ``allow_long`` (the CLI's ``--long-run``): a typo must not start a
#: run of days.
MAX_DURATION_S = 600.0
MAX_LOAD_EVENTS = 100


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
        adapt: the gait that adapts to the estimated load (the step length
            from the feasibility map; multibody straight walks, see
            :class:`cartpush_drake.systems.gait_adapter.GaitAdapter`).
        trim: the ZMP reference trimmed per support foot from the measured
            ZMP under a load (multibody;
            :class:`cartpush_drake.systems.zmp_trim.ZmpTrim`).
        route: the cart's route, goal poses or velocity commands
            (:class:`cartpush_drake.routes.RouteConfig`; multibody only); the
            footsteps follow it. None: the straight walk of ``walk``.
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
    adapt: GaitAdapterConfig = _profile_field("adapt")
    trim: ZmpTrimConfig = _profile_field("trim")
    plant: PlantConfig = dc.field(default_factory=PlantConfig)
    route: RouteConfig | None = None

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
            _check(not self.floor.patches or multibody,
                   "floor.patches need model: multibody (the wheels' contacts)")
            _check(self.observer.vertical_load == "model" or multibody,
                   "observer.vertical_load: measured needs model: multibody (the FSRs)")
            _check(not self.estimator.rolling_gate or multibody,
                   "estimator.rolling_gate needs model: multibody (leg odometry, encoders)")
            _check(multibody or not (self.sensors.faults or self.sensors.fault_detection),
                   "sensors.faults and sensors.fault_detection need model: multibody")
            _check(multibody or self.plant == PlantConfig(),
                   "plant: the realism terms need model: multibody")
            _check(multibody or not self.trim.enabled,
                   "trim.enabled needs model: multibody (the FSR ZMP)")
            _check(multibody or self.route is None,
                   "route: a route needs model: multibody (the reduced plant walks straight)")
            for name, value in _floats(self):
                _check(not math.isnan(value), f"{name} must be a number, got {value}")
        except ValueError as e:
            raise ScenarioError(str(e)) from None

    def _validate_sections(self) -> None:
        """Each section's own checks (its ``validate``)."""
        for section in (self.robot, self.load, self.walk, self.preview, self.reduced,
                        self.floor, self.cart, self.multibody, self.scheduler, self.observer,
                        self.estimator, self.sensors, self.plant, self.adapt, self.trim):
            section.validate()
        if self.route is not None:
            self.route.validate()
        if self.estimator.calibration_file:
            read_calibration(self.estimator.calibration_file)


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
    return read_text_file(path, ScenarioError)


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
    route = tree.get("route")
    plan = route.get("plan") if isinstance(route, dict) else None
    if isinstance(plan, dict) and isinstance(plan.get("map"), str) and plan["map"] \
            and not Path(plan["map"]).is_absolute():
        plan["map"] = str((base_dir / plan["map"]).resolve())


def parse_scenario(text: str, source: str = "<string>", base_dir: Path | None = None,
                   allow_long: bool = False) -> Scenario:
    """Parse scenario YAML text (see :func:`load_scenario`); relative file
    names in it (``estimator.calibration_file``, ``robot.mu_file``,
    ``route.plan.map``, ``base``)
    are relative to ``base_dir`` (default: the working directory).

    Resolution: the profile's scenario (:meth:`Scenario.for_profile`, the
    last ``profile:`` of the base chain, else ``default``), then each file of
    the chain from the deepest ``base:`` up: its sections' ``preset:``
    substituted (:func:`cartpush_drake.presets.apply_presets`), then its own
    keys on top (``yaml_load_typed(defaults=...)``: a list replaces the
    default's as a whole); finally the robot-side copies derived from
    ``robot`` (:func:`resolve_robot`). A file that writes one of those copies
    (:data:`DERIVED_KEYS`) with another value than ``robot`` gives is an error
    naming the ``robot.`` key; the same value is accepted, so that the
    resolved dump a run writes (``scenario.yaml``, every copy included)
    loads again.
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
