"""``LoopPacer``: when each loop of a run starts, and how many started late.

On a ``SimClock`` each loop advances the clock by exactly one period, as fast as the CPU allows;
with ``realtime`` the pacer also sleeps until the wall clock has caught up with the simulated one,
so the robot moves at the speed it would on the field (for a person watching), or ``speed`` times
that (0.5: half as fast, to watch closely; 2: twice as fast). On the monotonic
clock (hardware) each loop starts on the period's grid.

Either way a loop that starts late is an *overrun* (on the simulated clock with ``realtime``: late
by more than a period), and the pacing restarts from now: the loops after a slow one are not
bunched together to catch up, which would send a burst of commands to the motors.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from robotlib.clock import Clock, SimClock
from robotlib.validation import positive


class LoopPacer:
    """Starts each loop of a run on time; ``overruns`` counts the loops that started late.

    ``period`` is in seconds; ``speed`` (> 0) is simulated seconds per wall second with
    ``realtime``; ``wall`` and ``sleep`` (wall seconds) are the real clock and its sleep,
    replaceable for tests.

    :raises InputError: a ``speed`` that is not a number > 0.
    """

    def __init__(
        self,
        clock: Clock,
        period: float,
        *,
        realtime: bool = False,
        speed: float = 1.0,
        wall: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.clock = clock
        self.period = period
        self.realtime = realtime
        self.speed = positive("speed (simulated s per wall s)", speed)
        self.overruns = 0
        self._wall = wall
        self._sleep = sleep
        #: Simulated clock: the wall time at which the simulated clock read 0 (at ``speed``).
        self._epoch = wall()
        #: Wall clock: when the next loop is due.
        self._deadline = clock.now()
        #: The simulated clock, which ``wait`` advances (None: the wall clock).
        self._sim_clock = clock if isinstance(clock, SimClock) else None

    def restart(self) -> None:
        """Pace from now on (the run's first loop, after the backend and ``setup`` took their
        time)."""
        self._epoch = self._wall() - self.clock.now() / self.speed
        self._deadline = self.clock.now()

    def wait(self) -> None:
        """Return when the next loop is due (at once on a simulated clock without
        ``realtime``), the simulated clock one period further."""
        clock = self._sim_clock
        if clock is not None:
            clock.advance(self.period)
            if self.realtime:
                lag = self._epoch + clock.now() / self.speed - self._wall()
                if lag > 0:
                    self._sleep(lag)
                elif lag < -self.period / self.speed:  # late by more than a loop
                    self.overruns += 1
                    self._epoch -= lag
            return
        self._deadline += self.period
        now = self.clock.now()
        if now < self._deadline:
            self._sleep(self._deadline - now)
        else:
            self.overruns += 1
            self._deadline = now
