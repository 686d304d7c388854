"""Typed presets of the scenario's sections and the robot-side profiles.

A scenario file names a preset with a ``preset:`` key inside a section
(``sensors: {preset: nao}``, ``plant: {preset: realistic}``,
``plant: {cart: {preset: realistic}}``); the preset replaces that section's
defaults and the section's other keys are read on top of it. A preset is
found by the section's dataclass (:data:`PRESETS`), so it works wherever that
dataclass appears in the tree.

A profile (``profile: default`` or ``profile: paper``) gives the robot-side
sections (``observer``, ``estimator``, ``scheduler``, ``preview``'s lever
arm, ``sensors.fault_detection``) their defaults under everything a file
writes. Each profile is one function here: :func:`default_profile` (the real
robot's settings) and :func:`paper_profile` (the paper's reproduction, the
systems' own neutral defaults: windowed estimator, a time trigger with the
nearest gains, the com-height lever arm of eq. (4)).

This module sits below :mod:`cartpush_drake.scenario` and imports only the
section dataclasses.
"""

from __future__ import annotations

import copy
import dataclasses as dc
import math
from collections.abc import Callable

from cartpush_drake.dynamics import LeverArmConfig
from cartpush_drake.preview import PreviewConfig
from cartpush_drake.realism import PlantConfig, SensorsConfig
from cartpush_drake.robots.cart_realism import CartRealismConfig
from cartpush_drake.robots.servos import ServoConfig
from cartpush_drake.systems.encoders import EncoderConfig
from cartpush_drake.systems.force_observer import ForceObserverConfig
from cartpush_drake.systems.fsr_sensors import FsrSensorsConfig
from cartpush_drake.systems.fsr_tare import FsrTareConfig
from cartpush_drake.systems.gain_scheduler import SchedulerConfig
from cartpush_drake.systems.gait_adapter import GaitAdapterConfig
from cartpush_drake.systems.imu import ImuConfig
from cartpush_drake.systems.mass_estimator import MassEstimatorConfig
from cartpush_drake.systems.zmp_trim import ZmpTrimConfig

PRESET_KEY = "preset"


def nao_sensors() -> SensorsConfig:
    """The NAO's sensors as the realistic studies model them: FSR noise
    0.3 N, the first FSR biased +1 N, 0.025 N quantisation; accelerometer
    noise 0.05 m/s² and bias 0.05 m/s² per axis, gyro noise 0.01 rad/s,
    attitude noise 0.1° and a 0.25° roll / 0.5° pitch attitude bias; 12-bit
    joint encoders (2π/4096 rad); the in-air FSR tare from the plan with a
    0.2 swing margin. Faults and their detection are not part of it."""
    deg = math.pi / 180.0
    return SensorsConfig(
        fsr=FsrSensorsConfig(noise_std=0.3, bias=[1.0] + [0.0] * 7, quantization=0.025),
        imu=ImuConfig(accel_noise_std=0.05, accel_bias=[0.05, 0.05, 0.05], gyro_noise_std=0.01,
                      orientation_noise_std=0.1 * deg,
                      orientation_bias=[0.25 * deg, 0.5 * deg, 0.0]),
        encoders=EncoderConfig(resolution=2.0 * math.pi / 4096),
        tare=FsrTareConfig(enabled=True, source="plan", swing_margin=0.2))


def ideal_sensors() -> SensorsConfig:
    """Ideal sensors: no noise, bias or quantisation, no tare, no fault
    detection (there is nothing to detect)."""
    return SensorsConfig()


#: The presets by section dataclass and name. A preset replaces the whole
#: section except the fields of :data:`PRESET_KEEPS`.
PRESETS: dict[type, dict[str, Callable[[], object]]] = {
    SensorsConfig: {"nao": nao_sensors, "ideal": ideal_sensors},
    PlantConfig: {"realistic": PlantConfig.realistic, "ideal": PlantConfig},
    CartRealismConfig: {"realistic": CartRealismConfig.realistic, "ideal": CartRealismConfig},
    ServoConfig: {"nao": ServoConfig.nao, "ideal": ServoConfig},
}

#: Fields a preset leaves as they were (the robot-side profile's): the NAO
#: sensors preset keeps the injected faults and the profile's fault detection.
PRESET_KEEPS: dict[tuple[type, str], tuple[str, ...]] = {
    (SensorsConfig, "nao"): ("faults", "fault_detection", "fsr_saturation"),
}


def default_profile() -> dict[str, object]:
    """The robot-side defaults of the real robot, by section: the force
    observer with the measured hand height, a Kalman filter and the measured
    vertical load; the per-step change detector (per-side scatter, the
    rolling gate, a provisional first step of each side and blend step, the
    pair test); interpolated gains re-targeted on each confirmed change and
    blended in over 2 s per 4 kg; the controller's lever arm at the hands;
    FSR fault detection; the step length adapted to the estimated load by the
    feasibility map; the ZMP reference trimmed per support foot from the
    measured ZMP under a load."""
    return {
        "preview": PreviewConfig(lever_arm=LeverArmConfig(source="hand_height")),
        "observer": ForceObserverConfig(lever_arm=LeverArmConfig(source="hand_height"),
                                        estimate="kalman", vertical_load="measured"),
        "estimator": MassEstimatorConfig(
            mode="changes", skip_steps=0, window_steps=4, change_threshold_kg=0.6,
            change_sigma_factor=5.0, change_per_side=True, max_mass_kg=12.0,
            rolling_gate=True, first_step_provisional=True, provisional_steps=2,
            change_pair_sigma_factor=2.5, blend_step_provisional=True),
        "scheduler": SchedulerConfig(mode="interpolate", trigger="change",
                                     mass_source="estimate", ramp_duration=2.0,
                                     ramp_reference_kg=4.0),
        "sensors": dc.replace(nao_sensors(), fault_detection=True),
        "adapt": GaitAdapterConfig(enabled=True),
        "trim": ZmpTrimConfig(enabled=True),
    }


def paper_profile() -> dict[str, object]:
    """The robot-side defaults of the paper's reproduction (Fig. 4–8): the
    systems' own defaults (low-pass observer, the windowed estimator, the
    com-height lever arm) with the nearest gains and the manual (time)
    trigger; no fault detection; a fixed gait; no trim."""
    return {
        "preview": PreviewConfig(),
        "observer": ForceObserverConfig(),
        "estimator": MassEstimatorConfig(),
        "scheduler": SchedulerConfig(mode="nearest", trigger="time"),
        "sensors": nao_sensors(),
        "adapt": GaitAdapterConfig(),
        "trim": ZmpTrimConfig(),
    }


#: The robot-side profiles a scenario's ``profile:`` may name.
PROFILES: dict[str, Callable[[], dict[str, object]]] = {
    "default": default_profile, "paper": paper_profile}


def profile_sections(name: str) -> dict[str, object]:
    """The sections of the profile ``name`` (new objects each call).

    Raises:
        ValueError: an unknown profile (one line naming the known ones).
    """
    if name not in PROFILES:
        raise ValueError(f"unknown profile {name!r} (one of: {', '.join(PROFILES)})")
    return PROFILES[name]()


def apply_presets(defaults, tree: dict):
    """``(defaults with the presets of tree substituted, tree without them)``.

    Walks the YAML tree ``tree`` alongside the dataclass tree ``defaults``; at
    each mapping with a ``preset:`` key the dataclass there is replaced by the
    named preset (:data:`PRESETS`). Neither argument is changed.

    Raises:
        ValueError: a preset on a section without presets, or an unknown
            preset name (one line naming the known ones).
    """
    defaults = copy.deepcopy(defaults)
    return defaults, _apply(defaults, tree, "")


def _apply(obj, tree, prefix: str):
    if not isinstance(tree, dict) or not dc.is_dataclass(obj):
        return tree
    rest = {}
    fields = {f.name for f in dc.fields(obj)}
    for key, value in tree.items():
        if key in fields and isinstance(value, dict) and dc.is_dataclass(getattr(obj, key)):
            sub = getattr(obj, key)
            if PRESET_KEY in value:
                value = dict(value)
                sub = _preset(sub, value.pop(PRESET_KEY), f"{prefix}{key}")
                setattr(obj, key, sub)
            rest[key] = _apply(sub, value, f"{prefix}{key}.")
        else:
            rest[key] = value
    return rest


def _preset(current, name, where: str):
    kind = type(current)
    known = PRESETS.get(kind)
    if known is None:
        sections = sorted({_section_name(k) for k in PRESETS})
        raise ValueError(f"{where}.preset: {where} has no presets (sections with presets: "
                         f"{', '.join(sections)})")
    if not isinstance(name, str) or name not in known:
        raise ValueError(f"{where}.preset: unknown preset {name!r} (one of: "
                         f"{', '.join(known)})")
    value = known[name]()
    keep = PRESET_KEEPS.get((kind, name), ())
    return dc.replace(value, **{k: getattr(current, k) for k in keep}) if keep else value


def _section_name(kind: type) -> str:
    return {SensorsConfig: "sensors", PlantConfig: "plant", CartRealismConfig: "plant.cart",
            ServoConfig: "plant.servos"}[kind]
