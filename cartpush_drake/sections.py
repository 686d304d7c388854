"""The ``multibody:`` section of a scenario: the full-physics settings (Drake's
plant settings, the PD servos, the arm pose, the stabiliser, fall detection,
the shove), a leaf below :mod:`cartpush_drake.scenario`."""

import dataclasses as dc

from pydrake.multibody.plant import MultibodyPlantConfig

from cartpush_drake.systems.walking_ik import WalkingIKConfig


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
