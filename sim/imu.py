"""``SimImu``: a gyro reading the true heading with a constant drift and Gaussian noise.

Heading (rad, CCW) is ``true + drift * elapsed + noise * N(0, 1)`` and the yaw rate (rad/s)
``true + drift + rate_noise * N(0, 1)``, sampled once per sensor update so every read in a loop
agrees. The noise does not accumulate; the drift does.
"""

from __future__ import annotations

import random

from robotlib.hardware.devices import Imu


class SimImu(Imu):
    """A simulated IMU; ``drift`` rad/s, ``noise`` rad, ``rate_noise`` rad/s."""

    def __init__(
        self,
        name: str,
        *,
        drift: float = 0.0,
        noise: float = 0.0,
        rate_noise: float = 0.0,
        rng: random.Random | None = None,
    ) -> None:
        super().__init__(name)
        self.drift = float(drift)
        self.noise = float(noise)
        self.rate_noise = float(rate_noise)
        self.rng = rng or random.Random(0)
        self._heading = 0.0
        self._rate = 0.0

    def sample(self, heading: float, rate: float, elapsed: float) -> None:
        """Take a reading of the true ``heading`` (rad), ``rate`` (rad/s), ``elapsed`` s after
        the drift started."""
        heading += self.drift * elapsed
        rate += self.drift
        if self.noise:
            heading += self.noise * self.rng.gauss(0.0, 1.0)
        if self.rate_noise:
            rate += self.rate_noise * self.rng.gauss(0.0, 1.0)
        self._heading = heading
        self._rate = rate

    def _raw_heading(self) -> float:
        return self._heading

    def _raw_angular_velocity(self) -> float:
        return self._rate
