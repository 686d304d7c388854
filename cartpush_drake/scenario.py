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
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from cartpush_drake import DIAGRAMS_DIR
from cartpush_drake.calibration import fitted_mu, read_calibration
from cartpush_drake.estimation import SensorFault
from cartpush_drake.gait import WalkConfig
from cartpush_drake.loads import LoadEvent, validate_schedule
from cartpush_drake.preview import PreviewConfig
from cartpush_drake.realism import PlantConfig
from cartpush_drake.robots.cart import CartConfig
from cartpush_drake.robots.floor import FLOOR_KINDS, FloorConfig
from cartpush_drake.systems.cart_lipm_plant import CartLipmConfig
from cartpush_drake.systems.encoders import EncoderConfig
from cartpush_drake.systems.force_observer import ForceObserverConfig
from cartpush_drake.systems.fsr_sensors import FsrSensorsConfig
from cartpush_drake.systems.fsr_tare import FsrTareConfig
from cartpush_drake.systems.gain_scheduler import SchedulerConfig
from cartpush_drake.systems.imu import ImuConfig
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
        time_step: plant step [s].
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

    time_step: float = 0.002  # [s]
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
        if not 0.0 < self.time_step <= 0.005:
            raise ValueError(f"multibody.time_step must be in (0, 5 ms], got {self.time_step}")
        if min(self.kp, self.kd, self.ankle_kp, self.ankle_kd) <= 0.0:
            raise ValueError("multibody PD gains must be > 0")
        if self.com_iterations < 0 or self.fdc_gain < 0 or self.fdc_leak <= 0:
            raise ValueError("com_iterations >= 0, fdc_gain >= 0 and fdc_leak > 0 needed")
        if not 0.0 <= self.backlash_compensation_rad <= 0.1:
            raise ValueError("multibody.backlash_compensation_rad must be in [0, 0.1] rad")
        if len(self.shove_force) != 2:
            raise ValueError("multibody.shove_force needs 2 values (x, y) [N]")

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

    def first(self) -> LoadEvent:
        """The first event (the single load; ``mass_kg`` 0 when there is none)."""
        events = self.schedule()
        return events[0] if events else LoadEvent(self.time, 0.0)


@dc.dataclass
class SensorsConfig:
    """The NAO's sensors in the multibody model (defaults: ideal).

    Args:
        fsr: the 8 foot force sensors (noise, bias, gain errors, quantisation).
        imu: the torso IMU (noise and biases).
        encoders: the joint encoders (quantisation, offsets).
        tare: the in-air FSR tare on the estimation side (off by default).
        faults: sensor faults injected in the simulated sensors
            (:class:`SensorFault`; none by default).
        fault_detection: the FSR fault detector after the tare (off by default;
            :mod:`~cartpush_drake.systems.fsr_fault_detector`).
    """

    fsr: FsrSensorsConfig = dc.field(default_factory=FsrSensorsConfig)
    imu: ImuConfig = dc.field(default_factory=ImuConfig)
    encoders: EncoderConfig = dc.field(default_factory=EncoderConfig)
    tare: FsrTareConfig = dc.field(default_factory=FsrTareConfig)
    faults: list[SensorFault] = dc.field(default_factory=list)
    fault_detection: bool = False

    def validate_faults(self, model: str) -> None:
        """Raise ValueError on a bad ``faults`` entry, or faults or the
        detector on a model without these sensors."""
        for i, fault in enumerate(self.faults):
            fault.validate(f"sensors.faults[{i}]")
        _check(model == "multibody" or not (self.faults or self.fault_detection),
               "sensors.faults and sensors.fault_detection need model: multibody")


@dc.dataclass
class MuConfig:
    """Where the controller's and the estimator's rolling coefficient come from.

    Args:
        source: "scenario": ``preview.friction_coefficient`` and
            ``estimator.friction_coefficient`` as written (the bundled
            scenarios give the nominal 0.07 of the flat floor); "identified":
            both are replaced by the fit in ``file``, as a user does on a new
            floor (an ``estimator.calibration_file`` still brings its own mu
            for the estimator; ``calibrate --mu-from`` writes the same fit).
        file: the ``identify_mu.json`` of ``cartpush-drake study identify-mu``
            (relative to the scenario file).
        floor: the floor entry of that file (default ``floor.kind``).
    """

    source: str = "scenario"
    file: str = ""
    floor: str = ""


@dc.dataclass
class Scenario:
    """One simulation: the model, the walk, the load and the four systems.

    Args:
        name: a short name (defaults to the file's stem).
        description: one line for humans.
        model: "reduced" (the paper's Matlab study: CartLipmPlant) or
            "multibody" (full physics: NAO + cart in a MultibodyPlant).
        duration: simulated time [s].
        random_seed: seed of every noise source (same seed, same run).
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
            (multibody; everything off by default).
        mu: where the controller's and the estimator's mu come from.
    """

    name: str = ""
    description: str = ""
    model: str = "reduced"
    duration: float = 16.0  # [s]
    random_seed: int = 0
    load: LoadConfig = dc.field(default_factory=LoadConfig)
    walk: WalkConfig = dc.field(default_factory=WalkConfig)
    preview: PreviewConfig = dc.field(default_factory=PreviewConfig)
    scheduler: SchedulerConfig = dc.field(default_factory=SchedulerConfig)
    observer: ForceObserverConfig = dc.field(default_factory=ForceObserverConfig)
    estimator: MassEstimatorConfig = dc.field(default_factory=MassEstimatorConfig)
    reduced: CartLipmConfig = dc.field(default_factory=CartLipmConfig)
    multibody: MultibodyConfig = dc.field(default_factory=MultibodyConfig)
    cart: CartConfig = dc.field(default_factory=CartConfig)
    floor: FloorConfig = dc.field(default_factory=FloorConfig)
    sensors: SensorsConfig = dc.field(default_factory=SensorsConfig)
    plant: PlantConfig = dc.field(default_factory=PlantConfig)
    mu: MuConfig = dc.field(default_factory=MuConfig)

    def validate(self, allow_long: bool = False) -> None:
        """Raise :class:`ScenarioError` on values that cannot be simulated (or,
        without ``allow_long``, beyond :data:`MAX_DURATION_S` and
        :data:`MAX_LOAD_EVENTS`)."""
        try:
            _check(allow_long or self.duration <= MAX_DURATION_S,
                   f"duration {self.duration:g} s is over {MAX_DURATION_S:g} s; pass "
                   "--long-run (allow_long=True) if you mean it")
            _check(allow_long or len(self.load.events) <= MAX_LOAD_EVENTS,
                   f"load.events: {len(self.load.events)} events is over "
                   f"{MAX_LOAD_EVENTS}; pass --long-run (allow_long=True) if you mean it")
            _check(self.model in ("reduced", "multibody"),
                   f"model must be 'reduced' or 'multibody', got {self.model!r}")
            _check(self.duration > 0, f"duration must be > 0 s, got {self.duration}")
            _check(self.load.mass_kg >= 0, f"load.mass_kg must be >= 0, got {self.load.mass_kg}")
            _check(self.load.time >= 0, f"load.time must be >= 0 s, got {self.load.time}")
            validate_schedule(self.load.events)
            _check(not any(e.drop for e in self.load.events) or self.model == "multibody",
                   "load.events: a drop needs model: multibody")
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
            _check(p.lever_arm.source != "hand_height" or self.model == "multibody",
                   "preview.lever_arm.source: hand_height needs model: multibody")
            r = self.reduced
            _check(r.robot_mass > 0 and r.com_height > 0, "reduced: robot_mass, com_height > 0")
            _check(r.friction_coefficient >= 0 and r.cart_mass >= 0,
                   "reduced: friction_coefficient, cart_mass >= 0")
            _check(min(r.zmp_noise, r.com_noise, r.acc_noise) >= 0, "reduced: noise std >= 0")
            _check(abs(r.slope_deg) < 45, "reduced.slope_deg must be within ±45°")
            r.lever_arm.validate("reduced.lever_arm")
            _check(r.lever_arm.source != "hand_height",
                   "reduced.lever_arm.source must be com_height or value (no hands)")
            mb = self.multibody
            _check(0 < mb.time_step <= self.preview.period,
                   "multibody.time_step must be in (0, preview.period]")
            _check(self.floor.kind in FLOOR_KINDS,
                   f"floor.kind must be {'|'.join(FLOOR_KINDS)}, got {self.floor.kind!r}")
            _check(self.floor.kind != "incline" or self.model == "multibody",
                   "floor.kind: incline needs model: multibody (reduced: reduced.slope_deg)")
            if self.floor.kind == "incline":  # the stack sets them from the floor
                for where, value in (("observer", self.observer.slope_deg),
                                     ("scheduler", self.scheduler.slope_deg),
                                     ("estimator", self.estimator.slope_deg)):
                    _check(value in (0.0, self.floor.slope_deg),
                           f"{where}.slope_deg: on an incline floor it is floor.slope_deg "
                           f"(leave it out), got {value}")
            _check(self.cart.chassis_mass > 0 and self.cart.load_mass >= 0,
                   "cart.chassis_mass > 0 and cart.load_mass >= 0 needed")
            mb.validate()
            fl = self.floor
            _check(fl.rolling_coefficient >= 0 and fl.carpet_rolling_coefficient >= 0
                   and fl.friction > 0, "floor: rolling coefficients >= 0, friction > 0")
            _check(abs(fl.slope_deg) < 30, "floor.slope_deg must be within ±30°")
            c = self.cart
            _check(min(c.wheel_mass, c.wheel_radius, c.wheelbase, c.track) > 0,
                   "cart: wheel_mass, wheel_radius, wheelbase, track > 0")
            fsr, imu = self.sensors.fsr, self.sensors.imu
            _check(len(fsr.bias) in (0, 8) and len(fsr.gain_error) in (0, 8),
                   "sensors.fsr.bias and gain_error need 8 values (or none)")
            _check(fsr.noise_std >= 0 and fsr.quantization >= 0 and fsr.gain_error_range >= 0,
                   "sensors.fsr: noise_std, quantization, gain_error_range >= 0")
            _check(len(imu.gyro_bias) in (0, 3) and len(imu.accel_bias) in (0, 3),
                   "sensors.imu.gyro_bias and accel_bias need 3 values (or none)")
            _check(min(imu.gyro_noise_std, imu.accel_noise_std, imu.orientation_noise_std) >= 0,
                   "sensors.imu noise std >= 0")
            self.scheduler.validate()
            self.observer.validate()
            _check(self.observer.vertical_load == "model" or self.model == "multibody",
                   "observer.vertical_load: measured needs model: multibody (the FSRs)")
            self.estimator.validate()
            _check(not self.estimator.rolling_gate or self.model == "multibody",
                   "estimator.rolling_gate needs model: multibody (leg odometry, encoders)")
            if self.estimator.calibration_file:
                read_calibration(self.estimator.calibration_file)
            self.sensors.tare.validate()
            self.sensors.validate_faults(self.model)
            self.plant.validate()
            for name, where in (("latency_ticks", "plant.sensors.fsr_latency_ticks"),
                                ("nonlinearity", "plant.sensors.fsr_nonlinearity"),
                                ("hysteresis", "plant.sensors.fsr_hysteresis"),
                                ("sole", "plant.sole")):
                _check(getattr(fsr, name) == getattr(FsrSensorsConfig(), name),
                       f"sensors.fsr.{name}: set it as {where} (the plant's realism)")
            _check(imu.latency_ticks == 0,
                   "sensors.imu.latency_ticks: set it as plant.sensors.imu_latency_ticks")
            _check(self.model == "multibody" or self.plant == PlantConfig(),
                   "plant: the realism terms need model: multibody")
            _check(self.mu.source in ("scenario", "identified"),
                   f"mu.source must be scenario|identified, got {self.mu.source!r}")
            _check(self.mu.source == "scenario" or bool(self.mu.file),
                   "mu.source: identified needs mu.file (an identify_mu.json)")
            for name, value in _floats(self):
                _check(not math.isnan(value), f"{name} must be a number, got {value}")
        except ValueError as e:
            raise ScenarioError(str(e)) from None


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


def load_scenario(path: str | Path, allow_long: bool = False) -> Scenario:
    """Load and validate a scenario file (a path, or a bundled scenario's name).

    Raises:
        ScenarioError: missing file, bad YAML, an unknown key, a wrong type
            or an invalid value; the message is a single line.
    """
    path = scenario_path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise ScenarioError(f"cannot read {path}: {e.strerror}") from None
    except UnicodeDecodeError as e:
        raise ScenarioError(f"{path}: not UTF-8 text (byte {e.start})") from None
    scenario = parse_scenario(text, source=str(path), base_dir=path.parent,
                              allow_long=allow_long)
    if not scenario.name:
        scenario.name = path.stem
    return scenario


def parse_scenario(text: str, source: str = "<string>", base_dir: Path | None = None,
                   allow_long: bool = False) -> Scenario:
    """Parse scenario YAML text (see :func:`load_scenario`); relative file
    names in it (``estimator.calibration_file``) are relative to ``base_dir``
    (default: the working directory)."""
    resolve_annotations(Scenario)
    if not text.strip():
        text = "{}"
    data = yaml_tree(text, source, ScenarioError)
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text)
    except Exception as e:  # yaml_load_typed raises RuntimeError/ValueError/YAMLError
        msg = (unknown_key(data, Scenario) or type_error(data, Scenario)
               or " ".join(str(e).split()) or type(e).__name__)
        raise ScenarioError(f"{source}: {msg}") from None
    cal = scenario.estimator.calibration_file
    if cal and base_dir is not None and not Path(cal).is_absolute():
        scenario.estimator.calibration_file = str((base_dir / cal).resolve())
    mu = scenario.mu
    if mu.file and base_dir is not None and not Path(mu.file).is_absolute():
        mu.file = str((base_dir / mu.file).resolve())
    scenario.validate(allow_long)
    for event in scenario.load.schedule():
        if event.time >= scenario.duration:
            raise ScenarioError(f"{source}: a load at {event.time:g} s is at or after the end "
                                f"of the run (duration {scenario.duration:g} s)")
    if mu.source == "identified":
        try:
            value = fitted_mu(mu.file, mu.floor or scenario.floor.kind)
        except ValueError as e:
            raise ScenarioError(f"{source}: mu.file: {e}") from None
        scenario.preview.friction_coefficient = value
        scenario.estimator.friction_coefficient = value
    return scenario

