"""``SimImu``: a gyro that errs as real ones do: bias drift, noise, scale-factor error, delay.

Each reading (rad, CCW) is taken once per sensor update, so every read in a loop agrees::

    heading = h0 + (1 + scale_error) * (true(t - delay) - h0) + integral of bias + noise * N(0, 1)
    rate    = (1 + scale_error) * true_rate(t - delay) + bias + rate_noise * N(0, 1)

``h0`` is the true heading at the first reading (the IMU starts out right). The gyro ``bias``
(rad/s) starts at ``drift`` and wanders as a random walk of ``drift_walk`` rad/s per sqrt(s);
its integral is the heading's drift, which accumulates, where the white ``noise`` does not.
``scale_error`` is the fraction by which the gyro over-reads every turn (a fraction of a percent
on real parts). ``delay`` (s) is how old a reading is when the robot reads it (the true motion
is interpolated between sensor updates); the IMU reports it as ``latency``, as the FTC SDK
reports an acquisition time, so odometry can bring the reading forward.
"""

from __future__ import annotations

import random
from math import sqrt

from robotlib.hardware.devices import Imu
from sim.sensors.gaussian import standard_normal


class SimImu(Imu):
    """A simulated IMU; ``drift`` rad/s, ``drift_walk`` rad/s/sqrt(s), ``noise`` rad,
    ``rate_noise`` rad/s, ``scale_error`` (fraction), ``delay`` s."""

    def __init__(
        self,
        name: str,
        *,
        drift: float = 0.0,
        drift_walk: float = 0.0,
        noise: float = 0.0,
        rate_noise: float = 0.0,
        scale_error: float = 0.0,
        delay: float = 0.0,
        rng: random.Random | None = None,
    ) -> None:
        super().__init__(name)
        self.drift = float(drift)
        self.drift_walk = float(drift_walk)
        self.noise = float(noise)
        self.rate_noise = float(rate_noise)
        self.scale = 1.0 + float(scale_error)
        self.delay = float(delay)
        self.rng = rng or random.Random(0)
        self._deviates = standard_normal(self.rng)  # all of this IMU's noise: next() draws
        self._bias = self.drift
        self._drifted = 0.0
        self._start = 0.0
        #: Recent true states (time, heading, rate), oldest first, back to ``delay`` ago (kept
        #: only when there is a delay). A list: it holds two or three, read by index each sample.
        self._history: list[tuple[float, float, float]] = []
        self._last_time: float | None = None
        self._heading = 0.0
        self._rate = 0.0

    def sample(self, heading: float, rate: float, elapsed: float) -> None:
        """Take a reading of the true, unwrapped ``heading`` (rad) and ``rate`` (rad/s),
        ``elapsed`` s after the IMU started (its bias drifts from then)."""
        last = self._last_time
        if last is None:
            self._start = heading
            last = 0.0
        self._last_time = elapsed
        dt = elapsed - last
        bias = self._bias
        if dt > 0.0:
            self._drifted += bias * dt
            if self.drift_walk:
                self._bias = bias = bias + self.drift_walk * sqrt(dt) * next(self._deviates)
        if self.delay:
            # The true state ``delay`` ago, interpolated between the samples around then.
            history = self._history
            history.append((elapsed, heading, rate))
            when = elapsed - self.delay
            while len(history) > 2 and history[1][0] <= when:
                del history[0]
            t0, heading, rate = history[0]
            if when > t0:  # after the trim the second sample is the first later than then
                t1, h1, r1 = history[1]
                f = (when - t0) / (t1 - t0)
                heading, rate = heading + f * (h1 - heading), rate + f * (r1 - rate)
        start, scale = self._start, self.scale
        reading = start + scale * (heading - start) + self._drifted
        measured_rate = scale * rate + bias
        if self.noise:
            reading += self.noise * next(self._deviates)
        if self.rate_noise:
            measured_rate += self.rate_noise * next(self._deviates)
        self._heading = reading
        self._rate = measured_rate

    def _raw_heading(self) -> float:
        return self._heading

    def _raw_angular_velocity(self) -> float:
        return self._rate

    def _raw_latency(self) -> float:
        return self.delay
