"""``SimEncoder``: a dead wheel rolling on the floor, counted in ticks.

A dead wheel is mounted at ``DeadWheelMount(x, y, direction)`` in the robot frame (m, m, and the
rolling direction in rad from +x). It rolls the travel of its contact point along that direction,
``(vx - omega * y, vy + omega * x) . (cos direction, sin direction)`` integrated over time, which
the plant's robot-frame odometer gives exactly.

Errors, each optional: ``slip`` multiplies every increment (one per sensor update, i.e. per control
loop or disturbance boundary) by ``1 + slip * N(0, 1)``; ``noise`` (m) adds Gaussian noise to each
reading without accumulating; the count is the continuous measured travel rounded to whole ticks at
each reading, so quantisation never accumulates either. A lifted wheel measures nothing.
As with motors, ``inverted`` is taken to describe the mounting: the raw count runs backwards.
"""

from __future__ import annotations

import math
import random
from typing import NamedTuple

from robotlib.hardware.devices import Encoder


class DeadWheelMount(NamedTuple):
    """Where a dead wheel touches the floor, robot frame: ``x``, ``y`` (m) and the ``direction``
    (rad, CCW from +x) along which it counts positive travel."""

    x: float
    y: float
    direction: float


class SimEncoder(Encoder):
    """A simulated dead-wheel encoder; ``rng`` gives its noise (seeded by the backend)."""

    def __init__(
        self,
        name: str,
        ticks_per_rev: float,
        wheel_radius: float,
        inverted: bool = False,
        *,
        mount: DeadWheelMount,
        slip: float = 0.0,
        noise: float = 0.0,
        rng: random.Random | None = None,
    ) -> None:
        super().__init__(name, ticks_per_rev, wheel_radius, inverted)
        self.mount = mount
        self.slip = float(slip)
        self.noise = float(noise)
        self.lifted = False
        self.rng = rng or random.Random(0)
        c, s = math.cos(mount.direction), math.sin(mount.direction)
        self._coefficients = (c, s, mount.x * s - mount.y * c)
        self._ticks_per_metre = 1.0 / self.distance_per_tick
        self.true_travel = 0.0
        self.measured_travel = 0.0
        self._raw = 0

    def roll(self, dx: float, dy: float, dtheta: float) -> None:
        """Roll by a robot-frame odometer increment (m, m, rad), with slip, unless lifted."""
        if self.lifted:
            return
        cx, cy, cw = self._coefficients
        increment = cx * dx + cy * dy + cw * dtheta
        self.true_travel += increment
        if self.slip:
            increment *= 1.0 + self.slip * self.rng.gauss(0.0, 1.0)
        self.measured_travel += increment

    def sample(self) -> None:
        """Take a reading: add the reading noise and count whole ticks."""
        travel = self.measured_travel
        if self.noise:
            travel += self.noise * self.rng.gauss(0.0, 1.0)
        ticks = round(travel * self._ticks_per_metre)
        self._raw = -ticks if self.inverted else ticks

    def _raw_ticks(self) -> int:
        return self._raw
