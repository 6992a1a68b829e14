"""``SimEncoder``: a dead wheel rolling on the floor, counted in ticks.

A dead wheel is mounted at ``DeadWheelMount(x, y, direction)`` in the robot frame (m, m, and the
rolling direction in rad from +x). It rolls the travel of its contact point along that direction,
``(vx - omega * y, vy + omega * x) . (cos direction, sin direction)`` integrated over time, which
the plant's robot-frame odometer gives exactly.

Errors, each optional: ``slip`` (m per sqrt(m), i.e. a fraction of the distance at 1 m) makes the
measured travel a random walk in distance: every increment (one per sensor update, i.e. per control
loop or disturbance boundary) gets a Gaussian error of standard deviation
``slip * sqrt(|increment| * 1 m)``, so after a wheel has rolled ``D`` metres its error has standard
deviation ``slip * sqrt(D * 1 m)`` (``slip`` = 0.002: 0.2 % at 1 m, 6.3 mm after 10 m), whatever the
loop period. ``noise`` (m) adds Gaussian noise to each reading without accumulating; the count is
the continuous measured travel rounded to whole ticks at each reading, so quantisation never
accumulates either. A lifted wheel measures nothing.

Mounting and sign: ``reversed`` is the physical fact (the encoder is mounted so that it counts down
when its wheel rolls along ``direction``): the raw count is ``(-1 if reversed else 1) * travel / (m
per tick)``. The config's ``inverted`` flag is the software's correction and is applied on top by
``Encoder``, so an encoder reads forward travel as positive only when ``inverted == reversed``.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable, Mapping, Sequence
from math import sqrt
from typing import NamedTuple

from robotlib.hardware.devices import Encoder
from robotlib.property_reader import each_reader
from sim.sensors.gaussian import standard_normal

#: ``round`` of a float, called directly: ``round()`` looks ``__round__`` up on every call.
_round = float.__round__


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
        reversed: bool = False,
        slip: float = 0.0,
        noise: float = 0.0,
        rng: random.Random | None = None,
    ) -> None:
        super().__init__(name, ticks_per_rev, wheel_radius, inverted)
        self.mount = mount
        self.reversed = bool(reversed)
        self.slip = float(slip)
        self.noise = float(noise)
        self.lifted = False
        self.rng = rng or random.Random(0)
        self._deviates = standard_normal(self.rng)  # all of this wheel's noise: next() draws
        c, s = math.cos(mount.direction), math.sin(mount.direction)
        self._coefficients = (c, s, mount.x * s - mount.y * c)
        # Raw ticks per metre of travel along ``direction``: negative when mounted reversed.
        self._ticks_per_metre = (-1.0 if reversed else 1.0) / self.distance_per_tick
        self.true_travel = 0.0
        self.measured_travel = 0.0
        self._raw = 0

    def roll(self, dx: float, dy: float, dtheta: float) -> None:
        """Roll by a robot-frame odometer increment (m, m, rad), with slip, unless lifted: the
        slip error of an increment ``d`` has standard deviation ``slip * sqrt(|d| * 1 m)``."""
        if self.lifted:
            return
        cx, cy, cw = self._coefficients
        increment = cx * dx + cy * dy + cw * dtheta
        self.true_travel += increment
        if self.slip and increment:
            increment += self.slip * sqrt(abs(increment)) * next(self._deviates)
        self.measured_travel += increment

    def sample(self) -> None:
        """Take a reading: add the reading noise and count whole ticks."""
        travel = self.measured_travel
        if self.noise:
            travel += self.noise * next(self._deviates)
        self._raw = _round(travel * self._ticks_per_metre)

    def _raw_ticks(self) -> int:
        return self._raw

    @staticmethod
    def ticks_reader(encoders: Mapping[str, SimEncoder]) -> Callable[[], dict[str, int]]:
        """A no-argument callable returning ``{key: encoder.ticks}`` for each of ``encoders``
        (key -> encoder), in one call: the run log reads every dead wheel's count every loop.
        ``reset()`` and ``inverted`` may change after it is made (it reads them every time)."""
        if any(
            type(encoder).ticks is not Encoder.ticks
            or type(encoder)._raw_ticks is not SimEncoder._raw_ticks
            for encoder in encoders.values()
        ):  # a subclass's own count: each read on its own
            return each_reader(encoders, "ticks")
        items = list(encoders.items())

        def read() -> dict[str, int]:
            counts = {}
            for key, encoder in items:
                raw = encoder._raw - encoder._offset  # as ``Encoder.ticks`` counts
                counts[key] = -raw if encoder.inverted else raw
            return counts

        return read


def roll_and_sample_all(
    encoders: Sequence[SimEncoder], dx: float, dy: float, dtheta: float
) -> None:
    """Roll each of ``encoders`` by a robot-frame odometer increment (m, m, rad), as ``roll``
    does, and take its reading, as ``sample`` does: one call for all the dead wheels, the
    backend's every read (a call a wheel would cost more than its arithmetic)."""
    for encoder in encoders:
        travel = encoder.measured_travel
        if not encoder.lifted:
            cx, cy, cw = encoder._coefficients
            increment = cx * dx + cy * dy + cw * dtheta
            encoder.true_travel += increment
            if encoder.slip and increment:
                size = increment if increment > 0.0 else -increment  # abs() costs a call
                increment += encoder.slip * sqrt(size) * next(encoder._deviates)
            encoder.measured_travel = travel = travel + increment
        if encoder.noise:
            travel += encoder.noise * next(encoder._deviates)
        encoder._raw = _round(travel * encoder._ticks_per_metre)
