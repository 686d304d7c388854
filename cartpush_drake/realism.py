"""The ``plant:`` section of a scenario: a simulated world that is not the
controller's model.

Without it (every term off, the default) the multibody plant agrees with
what the robot's side assumes: the link masses of the model, near-ideal
position servos, sensors without latency (and without FSR gain errors or a
range limit beyond those of ``sensors:``), FSR spheres as the feet's only
contacts, the floor's nominal C_rr and a wheel drag exactly C_rr·N, a handle
that passes no vertical force. Each term below makes the simulated robot, its
sensors, the cart or the floor differ from that model the way a real NAO,
cart and floor do, while the kinematic CoM, the walking IK, the observer and
the estimator keep the nominal model (the robot is told ``robot.mu``, never
the drawn floor's C_rr, :func:`~cartpush_drake.robots.cart_realism.plant_c_rr`).
The sizes of :meth:`PlantConfig.realistic` and their sources are documented
with each field's dataclass.

The ``sensors:`` section (:class:`SensorsConfig`, the NAO's sensor models
that the estimation side sees) lives here too, below the scenario tree and
its presets (:mod:`cartpush_drake.presets`).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from cartpush_drake.estimation import SensorFault
from cartpush_drake.robots import nao as nao_model
from cartpush_drake.robots.cart_realism import CartRealismConfig
from cartpush_drake.robots.mass_perturbation import MassPerturbationConfig
from cartpush_drake.robots.servos import ServoConfig
from cartpush_drake.systems.encoders import EncoderConfig
from cartpush_drake.systems.fsr_sensors import FsrSensorsConfig
from cartpush_drake.systems.fsr_tare import FsrTareConfig
from cartpush_drake.systems.imu import ImuConfig


@dc.dataclass
class PlantSensorsConfig:
    """Sensor effects that the estimation side does not model.

    Args:
        fsr_latency_ticks: the FSR readings arrive this many control ticks
            (10 ms) late [-] (the NAO's DCM delivers sensor values one to two
            cycles after sampling).
        imu_latency_ticks: the same for every IMU output [-].
        fsr_nonlinearity: relative error of the FSR characteristic at full
            scale (25 N) [-] (force-sensing resistors are calibrated to a few
            per cent; 0.05 is a typical residual after calibration).
        fsr_hysteresis: width of each FSR's loading/unloading loop as a
            fraction of full scale [-] (a few per cent for polymer FSRs).
        fsr_gain_error_range: each FSR's gain error is drawn once per
            ``random_seed``, uniform in ±this [-], in [0, 1) (a stream of its
            own: :func:`plant_fsr_gain_errors`), and added to the gain errors of
            ``sensors.fsr`` (its ``gain_error`` and the draw of its
            ``gain_error_range`` stay as they are). The Interlink Electronics
            FSR 400 Series data sheet gives a part-to-part force repeatability
            of ±6 % (one standard deviation, one batch), a drift under a
            standing load of < 5 % per decade of time and temperature shifts of
            −15 % to +10 %; :meth:`PlantConfig.realistic` assumes 0.1 (a
            standard deviation of 5.8 %).
        fsr_max_force: each FSR reading saturates at this force [N], > 0
            (default none). The NAO FSRs' range is 0–25 N (Aldebaran
            documentation, "FSRs", NAO6 hardware,
            http://doc.aldebaran.com/2-8/family/nao_technical/fsr_naov6.html);
            25 in :meth:`PlantConfig.realistic`. A saturated reading is flat
            (noise and bias are added before the limit).
    """

    fsr_latency_ticks: int = 0
    imu_latency_ticks: int = 0
    fsr_nonlinearity: float = 0.0  # [-]
    fsr_hysteresis: float = 0.0  # [-]
    fsr_gain_error_range: float = 0.0  # [-]
    fsr_max_force: float = math.inf  # [N]

    def validate(self) -> None:
        """Raise ValueError on a value that cannot be simulated."""
        if not (0 <= self.fsr_latency_ticks <= 10 and 0 <= self.imu_latency_ticks <= 10):
            raise ValueError("plant.sensors latencies must be 0..10 ticks")
        if not (0.0 <= self.fsr_nonlinearity < 1.0 and 0.0 <= self.fsr_hysteresis < 1.0):
            raise ValueError("plant.sensors.fsr_nonlinearity and fsr_hysteresis must be "
                             "in [0, 1)")
        if not 0.0 <= self.fsr_gain_error_range < 1.0:
            raise ValueError("plant.sensors.fsr_gain_error_range must be in [0, 1), got "
                             f"{self.fsr_gain_error_range}")
        if not self.fsr_max_force > 0.0:
            raise ValueError(f"plant.sensors.fsr_max_force must be > 0 N, got "
                             f"{self.fsr_max_force}")


#: Seed-sequence key of the plant's FSR gain errors (the other draws: 1 << 40
#: .. 1 << 43; the sensor noise uses the tick number).
_PLANT_GAIN_STREAM = 1 << 44


def plant_fsr_gain_errors(gain_error_range: float, seed: int) -> list[float]:
    """The 8 FSR gain errors of the plant [-], uniform in ±``gain_error_range``,
    from ``numpy.random.SeedSequence((seed, _PLANT_GAIN_STREAM))`` (empty for 0)."""
    if gain_error_range == 0.0:
        return []
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(
        (int(seed), _PLANT_GAIN_STREAM))))
    r = float(gain_error_range)
    return [float(g) for g in rng.uniform(-r, r, len(nao_model.FSR_NAMES))]


@dc.dataclass
class PlantConfig:
    """How the simulated world differs from the controller's model (all off).

    Args:
        masses: link masses and CoMs of the simulated NAO, drawn per robot
            (``robot_seed``).
        servos: the joint servos' lower stiffness, the motors' rotor inertia
            reflected through the gear ratios, joint friction and backlash
            (``ServoConfig.nao()`` is the realistic set).
        sensors: sensor latency, FSR non-linearity and hysteresis.
        sole: "spheres" (each of the 8 FSR spheres is a foot contact and its
            normal force the reading) or "plate" (each sole touches the floor
            at the corners of its outline and the FSRs read what a rigid plate
            on the four sensor sites passes to them: the FSR ZMP is no longer
            the contact CoP beyond the sensors' rectangle).
        cart: the cart's drag beyond C_rr·N (the floor's C_rr drawn around
            the nominal, a load-, speed- and rest-dependent law, viscous,
            bearing friction, swivel casters) and a handle that carries
            vertical load.
        floor_seed: the seed of the floor's C_rr draw (``cart.c_rr_spread``),
            >= 0, or −1 for the run's ``random_seed``: runs with one floor seed
            and different ``random_seed`` share one floor, e.g. to identify
            it with some seeds and test on it with others
            (:func:`~cartpush_drake.robots.cart_realism.plant_c_rr`).
        robot_seed: the seed of the simulated robot's own hardware draws (its
            link masses and CoMs, ``masses``; the gearbox play, ``servos``;
            the FSRs' gain errors, ``sensors.fsr_gain_error_range``), >= 0, or
            −1 for the run's ``random_seed``: runs with one robot seed and
            different ``random_seed`` are one robot with other sensor noise,
            e.g. to identify its floor with some seeds and test it with others.
    """

    masses: MassPerturbationConfig = dc.field(default_factory=MassPerturbationConfig)
    servos: ServoConfig = dc.field(default_factory=ServoConfig)
    sensors: PlantSensorsConfig = dc.field(default_factory=PlantSensorsConfig)
    sole: str = "spheres"
    cart: CartRealismConfig = dc.field(default_factory=CartRealismConfig)
    floor_seed: int = -1
    robot_seed: int = -1

    def hardware_seed(self, random_seed: int) -> int:
        """The seed of the robot's hardware draws: ``robot_seed``, or
        ``random_seed`` when it is −1."""
        return int(random_seed) if self.robot_seed < 0 else int(self.robot_seed)

    @classmethod
    def realistic(cls) -> PlantConfig:
        """The realistic world of the robustness study: link masses ±10 % and
        CoMs ±5 mm, the NAO's servos (:meth:`ServoConfig.nao`), one tick of
        FSR and IMU latency, 5 % FSR non-linearity, 3 % hysteresis, FSR gain
        errors ±10 % and the FSRs' 25 N range, plate soles and the realistic
        cart and floor (:meth:`CartRealismConfig.realistic`: C_rr ±30 %
        around the nominal, a load-, speed- and rest-dependent drag law)."""
        return cls(masses=MassPerturbationConfig(mass_rel=0.1, com_offset_m=0.005),
                   servos=ServoConfig.nao(),
                   sensors=PlantSensorsConfig(fsr_latency_ticks=1, imu_latency_ticks=1,
                                              fsr_nonlinearity=0.05, fsr_hysteresis=0.03,
                                              fsr_gain_error_range=0.1,
                                              fsr_max_force=25.0),
                   sole="plate", cart=CartRealismConfig.realistic())

    def sensor_configs(self, fsr: FsrSensorsConfig, imu: ImuConfig, seed: int = 0
                       ) -> tuple[FsrSensorsConfig, ImuConfig]:
        """The FSR and IMU models of the scenario's ``sensors:`` with these
        plant effects (latency, non-linearity, hysteresis, the sole, the
        plant's gain errors drawn from ``seed`` added to ``fsr.gain_error``,
        the smaller of the two saturations) added."""
        s = self.sensors
        gains = plant_fsr_gain_errors(s.fsr_gain_error_range, seed)
        if gains:
            gains = [g + float(e) for g, e in
                     zip(gains, fsr.gain_error or [0.0] * len(gains), strict=True)]
        return (dc.replace(fsr, latency_ticks=s.fsr_latency_ticks,
                           nonlinearity=s.fsr_nonlinearity, hysteresis=s.fsr_hysteresis,
                           sole=self.sole, gain_error=gains or list(fsr.gain_error),
                           max_force=min(fsr.max_force, s.fsr_max_force)),
                dc.replace(imu, latency_ticks=s.imu_latency_ticks))

    def validate(self) -> None:
        """Raise ValueError on a setting that cannot be simulated."""
        self.masses.validate()
        self.servos.validate()
        self.sensors.validate()
        self.cart.validate()
        if self.sole not in ("spheres", "plate"):
            raise ValueError(f"plant.sole must be spheres|plate, got {self.sole!r}")
        for name in ("floor_seed", "robot_seed"):
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, int) and v >= -1):
                raise ValueError(f"plant.{name} must be an integer >= 0 (or -1: the run's "
                                 f"random_seed), got {v!r}")


@dc.dataclass
class SensorsConfig:
    """The NAO's sensors in the multibody model (the dataclass defaults are
    ideal sensors; a scenario's default is the ``nao`` preset,
    :func:`cartpush_drake.presets.nao_sensors`).

    Args:
        fsr: the 8 foot force sensors (noise, bias, gain errors, quantisation).
        imu: the torso IMU (noise and biases).
        encoders: the joint encoders (quantisation, offsets).
        tare: the in-air FSR tare on the estimation side.
        faults: sensor faults injected in the simulated sensors
            (:class:`SensorFault`; none by default).
        fault_detection: the FSR fault detector after the tare
            (:mod:`~cartpush_drake.systems.fsr_fault_detector`); it reads
            the untared readings too, so a saturated FSR (flat at the top of
            its range) is never taken for a stuck one.
        fsr_saturation: the fault detector also completes saturated FSR
            readings from the weight balance (needs ``fault_detection``;
            off by default: ``benchmarks/RESULTS.md``, "FSR saturation").
    """

    fsr: FsrSensorsConfig = dc.field(default_factory=FsrSensorsConfig)
    imu: ImuConfig = dc.field(default_factory=ImuConfig)
    encoders: EncoderConfig = dc.field(default_factory=EncoderConfig)
    tare: FsrTareConfig = dc.field(default_factory=FsrTareConfig)
    faults: list[SensorFault] = dc.field(default_factory=list)
    fault_detection: bool = False
    fsr_saturation: bool = False

    def validate(self) -> None:
        """Raise ValueError on a sensor model that cannot be simulated, or on a
        plant effect written here instead of in ``plant:``. FSR gain errors
        (``gain_error``, ``gain_error_range``) and a ``max_force`` stay allowed
        here; the plant's (``plant.sensors.fsr_gain_error_range``,
        ``fsr_max_force``) come on top (:meth:`PlantConfig.sensor_configs`)."""
        fsr, imu = self.fsr, self.imu
        if not (len(fsr.bias) in (0, 8) and len(fsr.gain_error) in (0, 8)):
            raise ValueError("sensors.fsr.bias and gain_error need 8 values (or none)")
        if min(fsr.noise_std, fsr.quantization, fsr.gain_error_range) < 0:
            raise ValueError("sensors.fsr: noise_std, quantization, gain_error_range >= 0")
        if not (len(imu.gyro_bias) in (0, 3) and len(imu.accel_bias) in (0, 3)):
            raise ValueError("sensors.imu.gyro_bias and accel_bias need 3 values (or none)")
        if min(imu.gyro_noise_std, imu.accel_noise_std, imu.orientation_noise_std) < 0:
            raise ValueError("sensors.imu noise std >= 0")
        for name, where in (("latency_ticks", "plant.sensors.fsr_latency_ticks"),
                            ("nonlinearity", "plant.sensors.fsr_nonlinearity"),
                            ("hysteresis", "plant.sensors.fsr_hysteresis"),
                            ("sole", "plant.sole")):
            if getattr(fsr, name) != getattr(FsrSensorsConfig(), name):
                raise ValueError(f"sensors.fsr.{name}: set it as {where} (the plant's realism)")
        if imu.latency_ticks != 0:
            raise ValueError("sensors.imu.latency_ticks: set it as "
                             "plant.sensors.imu_latency_ticks")
        if self.fsr_saturation and not self.fault_detection:
            raise ValueError("sensors.fsr_saturation needs sensors.fault_detection: true")
        self.tare.validate()
        for i, fault in enumerate(self.faults):
            fault.validate(f"sensors.faults[{i}]")
