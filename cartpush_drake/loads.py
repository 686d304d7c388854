"""The load schedule: when which total mass is on the cart.

A schedule is a list of :class:`LoadEvent`, each giving the total mass on the
cart from its time on (0 removes the load), put on at once or ramped
linearly over ``ramp`` seconds, and optionally dropped onto the deck as a free
body (multibody). The mass before the first event is 0 (an event at t = 0:
the cart starts loaded).
"""

from __future__ import annotations

import dataclasses as dc
import math


@dc.dataclass
class LoadEvent:
    """One change of the load on the cart.

    Args:
        time: when the change starts [s] (any time, not only step boundaries).
        mass_kg: the total load on the cart from then on [kg] (0: removed).
        ramp: the change is spread linearly over this duration [s] (0: at once).
        drop: multibody: the added mass is a free box dropped onto the deck
            (real contact and impact) instead of a mass change of the deck's
            load body; needs an increase of the load, ``ramp = 0``, and must be
            the last event (the box stays on the cart).
        drop_height: the drop's height of the box's bottom above the deck [m].
    """

    time: float = 0.0  # [s]
    mass_kg: float = 0.0  # [kg]
    ramp: float = 0.0  # [s]
    drop: bool = False
    drop_height: float = 0.03  # [m]


def validate_schedule(events: list[LoadEvent], where: str = "load.events") -> None:
    """Raise ValueError (naming ``where``) on a schedule that cannot be simulated."""
    previous_end, previous_mass, drops = -math.inf, 0.0, 0
    for i, e in enumerate(events):
        name = f"{where}[{i}]"
        if not (e.time >= 0 and math.isfinite(e.time)):
            raise ValueError(f"{name}.time must be >= 0 s, got {e.time}")
        if not e.mass_kg >= 0:
            raise ValueError(f"{name}.mass_kg must be >= 0 kg, got {e.mass_kg}")
        if not e.ramp >= 0:
            raise ValueError(f"{name}.ramp must be >= 0 s, got {e.ramp}")
        if e.time < previous_end - 1e-9:
            raise ValueError(f"{name} starts at {e.time} s, before the previous event "
                             f"ends ({previous_end} s): events must be in time order")
        if drops:
            raise ValueError(f"{name}: a drop must be the last event (the box stays on)")
        if e.drop:
            drops += 1
            if e.ramp > 0 or e.mass_kg <= previous_mass:
                raise ValueError(f"{name}: a drop adds mass at once (ramp 0, mass_kg above "
                                 f"the previous {previous_mass} kg)")
            if not 0 < e.drop_height <= 0.2:
                raise ValueError(f"{name}.drop_height must be in (0, 0.2] m")
        previous_end, previous_mass = e.time + e.ramp, e.mass_kg


def load_mass_at(events: list[LoadEvent], t: float) -> float:
    """The scheduled total load on the cart at time ``t`` [kg].

    A step event applies from ``t >= time`` (1 ns tolerance); a ramped one
    moves linearly from the previous mass to its own over ``[time, time + ramp]``.
    """
    m = 0.0
    for e in events:
        if t < e.time - 1e-9:
            break
        if e.ramp > 0 and t < e.time + e.ramp:
            return m + (e.mass_kg - m) * (t - e.time) / e.ramp
        m = e.mass_kg
    return m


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
