"""``SimMotor``: a motor whose commands the sim plant latches and whose encoder reads its wheel.

Mounting and sign: ``reversed`` is the physical fact (the motor is mounted so that a positive raw
command turns its wheel backwards, as the mirrored right-side motors of a drivebase are); the
physical wheel turns ``raw * (-1 if reversed else 1)`` and the motor's encoder reads
``wheel angle * (-1 if reversed else 1)`` raw. The config's ``inverted`` flag is the software's
correction, applied on top by ``Motor``: a robot drives straight, and reads its wheels with the
right sign, only when every motor has ``inverted == reversed`` (a forgotten ``inverted: true`` on
the right side makes a mecanum robot spin on the spot, as it does on a real one). Units at the
output shaft: rad, rad/s.

A motor that is not part of the drivebase (an intake, a lift) spins unloaded: its speed is its
velocity command, or ``power * max_velocity``, from the moment it is set.

The encoder counts ``ticks_per_rev`` per output revolution (default 537.7, a goBILDA 312 rpm
gearmotor: 28 counts per motor turn through 19.2:1), as the hardware does: the position is the
whole number of counts passed (``ticks``), the velocity whole counts per second (what an FTC hub
reports), both given back in rad and rad/s. Zero power with ``ZeroPowerBehavior.FLOAT`` leaves the
windings open: every plant lets the wheel coast.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

from robotlib.errors import InputError
from robotlib.hardware.devices import ControlMode, Motor, ZeroPowerBehavior
from robotlib.property_reader import each_reader
from sim.plants.plant import Plant, WheelCommand

#: Encoder counts per output revolution of the default drive motor (goBILDA 5203, 312 rpm).
DEFAULT_TICKS_PER_REV = 537.7

# Read once: a member read from its Enum class costs several globals in Python 3.11
# (EnumType.__getattr__), and every loop commands every motor.
_POWER, _VELOCITY = ControlMode.POWER, ControlMode.VELOCITY
_FLOAT = ZeroPowerBehavior.FLOAT
#: ``tuple.__new__(WheelCommand, (mode, value, coast))`` builds the command without the Python
#: ``__new__`` that ``WheelCommand(...)`` runs; every loop commands every drive motor.
_new_tuple = tuple.__new__
#: ``round`` of a float, called directly: ``round()`` looks ``__round__`` up on every call.
_round = float.__round__


class SimMotor(Motor):
    """A drive motor bound to wheel ``wheel`` of ``plant``, or a free motor when ``plant`` is
    None; ``reversed`` as in the module docstring."""

    def __init__(
        self,
        name: str,
        max_velocity: float,
        inverted: bool = False,
        *,
        reversed: bool = False,
        plant: Plant | None = None,
        wheel: int = -1,
        ticks_per_rev: float = DEFAULT_TICKS_PER_REV,
    ) -> None:
        if not (math.isfinite(ticks_per_rev) and ticks_per_rev > 0.0):
            raise InputError(f"motor {name!r}: ticks_per_rev must be > 0, got {ticks_per_rev!r}")
        super().__init__(name, max_velocity, inverted)
        self.ticks_per_rev = float(ticks_per_rev)
        self._ticks_per_rad = ticks_per_rev / (2.0 * math.pi)
        self.reversed = bool(reversed)
        self._mount = -1.0 if reversed else 1.0
        self.plant = plant
        self.wheel = wheel
        self.wheel_command = WheelCommand(ControlMode.POWER, 0.0)
        self._free_angle = 0.0
        self._free_time: float | None = None

    def _apply_power(self, power: float) -> None:
        coast = power == 0.0 and self.zero_power_behavior is _FLOAT
        self.wheel_command = _new_tuple(WheelCommand, (_POWER, power * self._mount, coast))

    def _apply_velocity(self, velocity: float) -> None:
        self.wheel_command = _new_tuple(WheelCommand, (_VELOCITY, velocity * self._mount, False))

    def _wheel_speed(self) -> float:
        """Physical wheel speed (rad/s, positive rolling forward)."""
        if self.plant is not None:
            return self.plant.wheel_velocity(self.wheel)
        mode, value, _ = self.wheel_command
        return value if mode is _VELOCITY else value * self.max_velocity

    def advance_to(self, t: float) -> None:
        """Integrate a free motor's angle up to time ``t`` (s); drive motors follow the plant."""
        if self.plant is None:
            if self._free_time is not None:
                self._free_angle += self._wheel_speed() * (t - self._free_time)
            self._free_time = t

    @property
    def ticks(self) -> int:
        """The encoder's raw count: whole counts passed since the start (no inversion)."""
        return self._ticks()

    def _ticks(self) -> int:
        angle = self.plant.wheel_angle(self.wheel) if self.plant is not None else self._free_angle
        return math.floor(angle * self._mount * self._ticks_per_rad + 1e-9)

    def _raw_position(self) -> float:
        return self._ticks() / self._ticks_per_rad  # the log reads this every loop: no property

    def _raw_velocity(self) -> float:
        plant = self.plant
        speed = self._wheel_speed() if plant is None else plant.wheel_velocity(self.wheel)
        return _round(speed * self._mount * self._ticks_per_rad) / self._ticks_per_rad

    @property
    def velocity(self) -> float:
        """Encoder velocity of the output shaft (rad/s): ``Motor.velocity``, read in one call
        (the run log reads every motor's every loop)."""
        plant = self.plant
        speed = self._wheel_speed() if plant is None else plant.wheel_velocity(self.wheel)
        velocity = _round(speed * self._mount * self._ticks_per_rad) / self._ticks_per_rad
        return -velocity if self.inverted else velocity

    @staticmethod
    def velocity_reader(motors: Mapping[str, SimMotor]) -> Callable[[], dict[str, float]]:
        """A no-argument callable returning ``{key: motor.velocity}`` (rad/s) for each of
        ``motors`` (key -> motor), in one call: the run log reads every motor's every loop,
        and the plant's wheel speeds are read once for all of them."""
        plant = next(iter(motors.values())).plant if motors else None
        if plant is None or any(
            motor.plant is not plant or type(motor).velocity is not SimMotor.velocity
            for motor in motors.values()
        ):  # free motors, several plants, a subclass's own velocity: each read on its own
            return each_reader(motors, "velocity")
        # the wheel, mounting and counts a radian are fixed when a motor is built; ``inverted``
        # is the software's and may change (FTC's setDirection in init): read every time
        wheels = [
            (key, motor, motor.wheel, motor._mount, motor._ticks_per_rad)
            for key, motor in motors.items()
        ]

        def read() -> dict[str, float]:
            speeds = plant.wheel_velocities
            velocities = {}
            for key, motor, wheel, mount, ticks_per_rad in wheels:
                # as ``velocity`` computes it, to the bit
                velocity = _round(speeds[wheel] * mount * ticks_per_rad) / ticks_per_rad
                velocities[key] = -velocity if motor.inverted else velocity
            return velocities

        return read
