"""Disturbances scripted by time: shoves, wheels that lose grip, dead wheels that lift.

Times are seconds on the simulator's clock. The backend splits its integration at each event, so
an event happens at its exact time whatever the loop period.

- ``Shove``: the true pose jumps by (``dx``, ``dy``) m in the *field* frame and turns by
  ``dheading`` rad. It is a teleport: the robot's velocity is kept and **the dead wheels do not
  see it** (a real push would roll them partly). This is what the courses' "shoved 0.3 m toward
  +y" needs: the odometry keeps believing the old pose, so the run tests path recovery from a
  true-pose error, and the benchmark can measure it against ground truth.
- ``GripLoss``: drive wheel ``wheel`` (a drivebase role such as ``front_left``, or the motor's
  device name) stops gripping for ``duration`` s: it spins freely and drives nothing.
- ``DeadWheelLift``: dead-wheel encoder ``encoder`` (device name) stops measuring for
  ``duration`` s.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import Protocol

from robotlib.errors import InputError


def _check_time(kind: str, time: float, duration: float | None = None) -> None:
    if not (math.isfinite(time) and time >= 0.0):
        raise InputError(f"{kind}: time must be >= 0 s, got {time!r}")
    if duration is not None and not (math.isfinite(duration) and duration > 0.0):
        raise InputError(f"{kind}: duration must be > 0 s, got {duration!r}")


@dataclass(frozen=True)
class Shove:
    """Teleport the true pose by (dx, dy) m, field frame, and dheading rad at ``time`` s."""

    time: float
    dx: float = 0.0
    dy: float = 0.0
    dheading: float = 0.0

    def __post_init__(self) -> None:
        _check_time("Shove", self.time)


@dataclass(frozen=True)
class GripLoss:
    """Drive wheel ``wheel`` (role or motor name) slips freely from ``time`` for ``duration`` s."""

    time: float
    wheel: str
    duration: float

    def __post_init__(self) -> None:
        _check_time("GripLoss", self.time, self.duration)


@dataclass(frozen=True)
class DeadWheelLift:
    """Encoder ``encoder`` stops measuring from ``time`` for ``duration`` s."""

    time: float
    encoder: str
    duration: float

    def __post_init__(self) -> None:
        _check_time("DeadWheelLift", self.time, self.duration)


Disturbance = Shove | GripLoss | DeadWheelLift
DISTURBANCE_TYPES = {"shove": Shove, "grip_loss": GripLoss, "lift": DeadWheelLift}


class DisturbanceTarget(Protocol):
    """What a schedule acts on (the sim backend)."""

    def shove(self, dx: float, dy: float, dheading: float) -> None: ...

    def set_wheel_grip(self, wheel: str, gripping: bool) -> None: ...

    def set_dead_wheel_lifted(self, encoder: str, lifted: bool) -> None: ...


class DisturbanceSchedule:
    """Pending disturbance events in time order; overlapping grip losses or lifts of the same
    wheel nest (the wheel is back only when all of them have ended)."""

    def __init__(self) -> None:
        self._events: list[tuple[float, int, str, str, float, float, float]] = []
        self._order = 0
        self._depth: dict[tuple[str, str], int] = {}

    def add(self, disturbance: Disturbance) -> None:
        """Schedule ``disturbance`` (its start, and its end when it has a duration)."""
        if isinstance(disturbance, Shove):
            d = disturbance
            self._push(d.time, "shove", "", d.dx, d.dy, d.dheading)
        elif isinstance(disturbance, GripLoss):
            self._push(disturbance.time, "grip", disturbance.wheel, 1.0)
            self._push(disturbance.time + disturbance.duration, "grip", disturbance.wheel, -1.0)
        elif isinstance(disturbance, DeadWheelLift):
            self._push(disturbance.time, "lift", disturbance.encoder, 1.0)
            end = disturbance.time + disturbance.duration
            self._push(end, "lift", disturbance.encoder, -1.0)
        else:
            raise InputError(f"not a disturbance: {disturbance!r}")

    def _push(
        self, time: float, kind: str, name: str, a: float, b: float = 0.0, c: float = 0.0
    ) -> None:
        self._order += 1
        heapq.heappush(self._events, (time, self._order, kind, name, a, b, c))

    @property
    def next_time(self) -> float:
        """Time of the next pending event (s), infinity when none is left."""
        return self._events[0][0] if self._events else math.inf

    def __len__(self) -> int:
        return len(self._events)

    def apply_due(self, now: float, target: DisturbanceTarget) -> None:
        """Apply every event due at or before ``now`` to ``target``, in time order."""
        events = self._events
        while events and events[0][0] <= now:
            _, _, kind, name, a, b, c = heapq.heappop(events)
            if kind == "shove":
                target.shove(a, b, c)
                continue
            key = (kind, name)
            depth = self._depth.get(key, 0) + int(a)
            self._depth[key] = depth
            active = depth > 0
            if kind == "grip":
                target.set_wheel_grip(name, not active)
            else:
                target.set_dead_wheel_lifted(name, active)
