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
"""

from __future__ import annotations

from robotlib.hardware.devices import ControlMode, Motor
from sim.plant import Plant, WheelCommand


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
    ) -> None:
        super().__init__(name, max_velocity, inverted)
        self.reversed = bool(reversed)
        self._mount = -1.0 if reversed else 1.0
        self.plant = plant
        self.wheel = wheel
        self.wheel_command = WheelCommand(ControlMode.POWER, 0.0)
        self._free_angle = 0.0
        self._free_time: float | None = None

    def _apply_power(self, power: float) -> None:
        self.wheel_command = WheelCommand(ControlMode.POWER, power * self._mount)

    def _apply_velocity(self, velocity: float) -> None:
        self.wheel_command = WheelCommand(ControlMode.VELOCITY, velocity * self._mount)

    def _wheel_speed(self) -> float:
        """Physical wheel speed (rad/s, positive rolling forward)."""
        if self.plant is not None:
            return self.plant.wheel_velocities[self.wheel]
        mode, value = self.wheel_command
        return value if mode is ControlMode.VELOCITY else value * self.max_velocity

    def advance_to(self, t: float) -> None:
        """Integrate a free motor's angle up to time ``t`` (s); drive motors follow the plant."""
        if self.plant is None:
            if self._free_time is not None:
                self._free_angle += self._wheel_speed() * (t - self._free_time)
            self._free_time = t

    def _raw_position(self) -> float:
        angle = self.plant.wheel_angles[self.wheel] if self.plant is not None else self._free_angle
        return angle * self._mount

    def _raw_velocity(self) -> float:
        return self._wheel_speed() * self._mount
