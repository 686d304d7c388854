"""Scenario files: typed dataclasses loaded with Drake's ``yaml_load_typed``.

A scenario is one YAML file in ``diagrams/``; every key is optional and falls
back to the documented default, unknown keys and wrong types are errors. Units
are SI (m, s, kg, N) unless a field name says otherwise (``_deg``).
"""


import dataclasses as dc
import math
import typing
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from cartpush_drake.cart import CartConfig, FloorConfig
from cartpush_drake.gait import WalkConfig
from cartpush_drake.multibody import MultibodyConfig
from cartpush_drake.preview import PreviewConfig
from cartpush_drake.systems.cart_lipm_plant import CartLipmConfig
from cartpush_drake.systems.encoders import EncoderConfig
from cartpush_drake.systems.force_observer import ForceObserverConfig
from cartpush_drake.systems.fsr_sensors import FsrSensorsConfig
from cartpush_drake.systems.fsr_tare import FsrTareConfig
from cartpush_drake.systems.gain_scheduler import SchedulerConfig
from cartpush_drake.systems.imu import ImuConfig
from cartpush_drake.systems.mass_estimator import MassEstimatorConfig


class ScenarioError(ValueError):
    """A scenario that cannot be loaded or run; its message is one line."""


@dc.dataclass
class LoadConfig:
    """The unknown load put on the cart.

    Args:
        mass_kg: the load [kg] (0: the cart stays empty).
        time: when it is put on the cart [s].
    """

    mass_kg: float = 0.0  # [kg]
    time: float = 4.0  # [s]


@dc.dataclass
class SensorsConfig:
    """The NAO's sensors in the multibody model (defaults: ideal).

    Args:
        fsr: the 8 foot force sensors (noise, bias, gain errors, quantisation).
        imu: the torso IMU (noise and biases).
        encoders: the joint encoders (quantisation, offsets).
        tare: the in-air FSR tare on the estimation side (off by default).
    """

    fsr: FsrSensorsConfig = dc.field(default_factory=FsrSensorsConfig)
    imu: ImuConfig = dc.field(default_factory=ImuConfig)
    encoders: EncoderConfig = dc.field(default_factory=EncoderConfig)
    tare: FsrTareConfig = dc.field(default_factory=FsrTareConfig)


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
        floor: the floor: flat, carpet or slope, and its rolling coefficient
            (multibody).
        sensors: the FSR and IMU models (multibody).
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

    def validate(self) -> None:
        """Raise :class:`ScenarioError` on values that cannot be simulated."""
        try:
            _check(self.model in ("reduced", "multibody"),
                   f"model must be 'reduced' or 'multibody', got {self.model!r}")
            _check(self.duration > 0, f"duration must be > 0 s, got {self.duration}")
            _check(self.load.mass_kg >= 0, f"load.mass_kg must be >= 0, got {self.load.mass_kg}")
            _check(self.load.time >= 0, f"load.time must be >= 0 s, got {self.load.time}")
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
            _check(p.lever_arm >= 0 or self.model == "multibody",
                   "preview.lever_arm < 0 (the hand height) needs model: multibody")
            r = self.reduced
            _check(r.robot_mass > 0 and r.com_height > 0, "reduced: robot_mass, com_height > 0")
            _check(r.friction_coefficient >= 0 and r.cart_mass >= 0,
                   "reduced: friction_coefficient, cart_mass >= 0")
            _check(min(r.zmp_noise, r.com_noise, r.acc_noise) >= 0, "reduced: noise std >= 0")
            _check(abs(r.slope_deg) < 45, "reduced.slope_deg must be within ±45°")
            mb = self.multibody
            _check(0 < mb.time_step <= self.preview.period,
                   "multibody.time_step must be in (0, preview.period]")
            _check(self.floor.kind in ("flat", "carpet", "slope"),
                   f"floor.kind must be flat|carpet|slope, got {self.floor.kind!r}")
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
            self.estimator.validate()
            self.sensors.tare.validate()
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
        elif isinstance(v, float):
            yield prefix + f.name, v


def load_scenario(path: str | Path) -> Scenario:
    """Load and validate a scenario file.

    Raises:
        ScenarioError: missing file, bad YAML, an unknown key, a wrong type
            or an invalid value; the message is a single line.
    """
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"scenario file not found: {path}")
    try:
        text = path.read_text()
    except OSError as e:
        raise ScenarioError(f"cannot read {path}: {e.strerror}") from None
    scenario = parse_scenario(text, source=str(path))
    if not scenario.name:
        scenario.name = path.stem
    return scenario


def _resolve_annotations(cls, seen=None) -> None:
    """Turn string annotations (``from __future__ import annotations``) of a
    dataclass tree into types, as ``yaml_load_typed`` reads ``field.type``."""
    seen = set() if seen is None else seen
    if cls in seen:
        return
    seen.add(cls)
    hints = typing.get_type_hints(cls)
    for f in dc.fields(cls):
        f.type = hints[f.name]
        if dc.is_dataclass(f.type):
            _resolve_annotations(f.type, seen)


def parse_scenario(text: str, source: str = "<string>") -> Scenario:
    """Parse scenario YAML text (see :func:`load_scenario`)."""
    _resolve_annotations(Scenario)
    if not text.strip():
        text = "{}"
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text)
    except Exception as e:  # yaml_load_typed raises RuntimeError/ValueError/YAMLError
        msg = " ".join(str(e).split()) or type(e).__name__
        raise ScenarioError(f"{source}: {msg}") from None
    scenario.validate()
    return scenario
