"""Device interfaces every backend implements: ``Motor``, ``Encoder``, ``Imu``.

A backend subclasses these and fills in the ``_raw_*`` / ``_apply_*`` methods; the public methods
here do the part that is the same everywhere (validation, clamping, inversion, offsets), so a motor
behaves identically in the simulator and on a CAN bus.

Units: a motor's position and velocity are at its output shaft (the wheel), in rad and rad/s.

Once a run is over the runner *closes* every device (``HardwareMap.close``): a closed motor is
commanded to zero, and any later ``set_power``/``set_velocity``, from any thread, raises
``OpModeStopped`` (which also unwinds a ``LinearOpMode`` thread that never reached a sync point)
and leaves the motor at zero. ``stop()`` is always allowed: a zero command is never unsafe.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from enum import Enum

from robotlib.errors import InputError, OpModeStopped
from robotlib.geometry import wrap_angle
from robotlib.validation import number, positive


class ControlMode(Enum):
    """What the last command asked a motor for."""

    POWER = "power"
    VELOCITY = "velocity"


class ZeroPowerBehavior(Enum):
    """What a motor does at zero power (the FTC SDK's and FTCLib's ``ZeroPowerBehavior``):
    ``BRAKE`` shorts the windings, so the back-EMF brakes the motor to a stop; ``FLOAT`` leaves
    them open, so it coasts. An ODrive axis (``CanMotor``) holds 0 rev/s for ``BRAKE`` and
    drives 0 Nm for ``FLOAT``."""

    BRAKE = "brake"
    FLOAT = "float"


# The modes as module constants for the commands of every loop: in Python 3.11 a member read from
# its Enum class goes through EnumType.__getattr__, several times the cost of a global.
_POWER, _VELOCITY = ControlMode.POWER, ControlMode.VELOCITY
_PI, _NEG_PI = math.pi, -math.pi


class Device(ABC):  # noqa: B024 (a common base, abstract only through its subclasses)
    """Anything held in a ``HardwareMap``; knows its own name."""

    def __init__(self, name: str) -> None:
        self.name = name
        #: True once the run that used this device is over (``close()``).
        self.closed = False

    def close(self) -> None:
        """End this device's run: it refuses commands from now on (a sensor keeps reading)."""
        self.closed = True

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


class Motor(Device):
    """A motor with its encoder.

    ``set_power`` takes a normalised duty cycle in [-1, 1] (clamped); ``set_velocity`` takes rad/s
    at the output shaft, clamped to +-``max_velocity``. ``inverted`` flips the sign of both commands
    and readings, so a drivebase never has to know which way a motor is mounted.
    ``zero_power_behavior`` says whether zero power brakes or coasts.
    """

    def __init__(self, name: str, max_velocity: float, inverted: bool = False) -> None:
        super().__init__(name)
        self.max_velocity = positive(f"motor {name!r}: max_velocity", max_velocity, unit="rad/s")
        self.inverted = inverted
        self.mode = ControlMode.POWER
        self.command = 0.0
        #: The shaft velocity the last command asks for (rad/s): the velocity setpoint, or the
        #: power times ``max_velocity``; zero once stopped. Read-only (the commands keep it).
        self.commanded_velocity = 0.0
        self._zero_power_behavior = ZeroPowerBehavior.BRAKE

    @property
    def zero_power_behavior(self) -> ZeroPowerBehavior:
        """``BRAKE`` (the default) or ``FLOAT``: what zero power does; a motor at zero power
        changes at once."""
        return self._zero_power_behavior

    @zero_power_behavior.setter
    def zero_power_behavior(self, behavior: ZeroPowerBehavior) -> None:
        if not isinstance(behavior, ZeroPowerBehavior):
            raise InputError(
                f"motor {self.name!r}: zero_power_behavior must be a ZeroPowerBehavior, "
                f"got {behavior!r}"
            )
        self._zero_power_behavior = behavior
        if self.mode is ControlMode.POWER and self.command == 0.0:
            self._apply_power(0.0)

    def set_power(self, power: float) -> None:
        """Command a duty cycle in [-1, 1]; values outside are clamped, NaN, inf and anything but
        a number (None, a list) refused with ``InputError``."""
        if type(power) is not float:
            power = number(f"motor {self.name!r}: power", power)
        if not -1.0 <= power <= 1.0:
            if not math.isfinite(power):
                raise InputError(f"motor {self.name!r}: power must be finite, got {power!r}")
            power = 1.0 if power > 0.0 else -1.0
        if self.closed:
            self._refuse("set_power")
        self.mode = _POWER
        self.command = power
        self.commanded_velocity = power * self.max_velocity
        self._apply_power(-power if self.inverted else power)
        if self.closed:  # closed by another thread while this command was on its way
            self._refuse("set_power")

    def set_velocity(self, velocity: float) -> None:
        """Command a shaft velocity in rad/s, clamped to +-``max_velocity``; NaN, inf and anything
        but a number refused with ``InputError``."""
        if type(velocity) is not float:
            velocity = number(f"motor {self.name!r}: velocity", velocity)
        limit = self.max_velocity
        if not -limit <= velocity <= limit:
            if not math.isfinite(velocity):
                raise InputError(f"motor {self.name!r}: velocity must be finite, got {velocity!r}")
            velocity = limit if velocity > 0.0 else -limit
        if self.closed:
            self._refuse("set_velocity")
        self.mode = _VELOCITY
        self.command = self.commanded_velocity = velocity
        self._apply_velocity(-velocity if self.inverted else velocity)
        if self.closed:  # closed by another thread while this command was on its way
            self._refuse("set_velocity")

    def stop(self) -> None:
        """Command zero power (allowed after ``close()`` too)."""
        self.mode = _POWER
        self.command = self.commanded_velocity = 0.0
        self._apply_power(0.0)

    def close(self) -> None:
        """Command zero power and refuse every later command (the run is over)."""
        self.closed = True
        self.stop()

    def _refuse(self, method: str) -> None:
        self.stop()
        raise OpModeStopped(
            f"motor {self.name!r}: {method} after the run ended; the motor stays stopped"
        )

    @property
    def position(self) -> float:
        """Encoder position of the output shaft (rad)."""
        position = self._raw_position()  # the sign inline: the run log reads this every loop
        return -position if self.inverted else position

    @property
    def velocity(self) -> float:
        """Encoder velocity of the output shaft (rad/s)."""
        velocity = self._raw_velocity()
        return -velocity if self.inverted else velocity

    @abstractmethod
    def _apply_power(self, power: float) -> None:
        """Send a duty cycle in [-1, 1] (already clamped and sign-corrected) to the hardware."""

    @abstractmethod
    def _apply_velocity(self, velocity: float) -> None:
        """Send a velocity setpoint in rad/s (already clamped and sign-corrected)."""

    @abstractmethod
    def _raw_position(self) -> float:
        """Shaft position in rad as the hardware reports it (no inversion applied)."""

    @abstractmethod
    def _raw_velocity(self) -> float:
        """Shaft velocity in rad/s as the hardware reports it (no inversion applied)."""


class Encoder(Device):
    """A quadrature encoder on a wheel (typically a dead wheel), read in ticks.

    ``distance`` (m) is the arc the wheel has rolled since the last ``reset()``:
    ticks / ``ticks_per_rev`` * 2 pi * ``wheel_radius``, sign-flipped when ``inverted``.
    """

    def __init__(
        self, name: str, ticks_per_rev: float, wheel_radius: float, inverted: bool = False
    ) -> None:
        super().__init__(name)
        self._ticks_per_rev = positive(f"encoder {name!r}: ticks_per_rev", ticks_per_rev)
        self._wheel_radius = positive(f"encoder {name!r}: wheel_radius", wheel_radius, unit="m")
        self._distance_per_tick = 2.0 * math.pi * self._wheel_radius / self._ticks_per_rev
        self.inverted = inverted
        self._offset = 0

    @property
    def ticks_per_rev(self) -> float:
        return self._ticks_per_rev

    @property
    def wheel_radius(self) -> float:
        """Radius of the wheel the encoder turns with (m)."""
        return self._wheel_radius

    @property
    def ticks(self) -> int:
        """Ticks counted since the last ``reset()`` (sign-corrected)."""
        raw = self._raw_ticks() - self._offset
        return -raw if self.inverted else raw

    @property
    def distance_per_tick(self) -> float:
        """Metres of wheel travel per tick."""
        return self._distance_per_tick

    @property
    def distance(self) -> float:
        """Metres the wheel has rolled since the last ``reset()``."""
        raw = self._raw_ticks() - self._offset
        return (-raw if self.inverted else raw) * self._distance_per_tick

    @property
    def raw_distance(self) -> float:
        """Metres the wheel has rolled since the hardware started counting, sign-corrected but
        unaffected by ``reset()``: odometry reads this, so resetting the encoder never moves the
        pose."""
        raw = self._raw_ticks()
        return (-raw if self.inverted else raw) * self._distance_per_tick

    def reset(self) -> None:
        """Make the current reading zero."""
        self._offset = self._raw_ticks()

    @abstractmethod
    def _raw_ticks(self) -> int:
        """The hardware's running tick count."""


class Imu(Device):
    """A gyro / IMU: heading (rad, CCW positive, wrapped to (-pi, pi]) and yaw rate (rad/s)."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._offset = 0.0

    @property
    def heading(self) -> float:
        """Heading since the last ``reset_heading`` (rad, (-pi, pi])."""
        return wrap_angle(self._raw_heading() - self._offset)

    @property
    def raw_heading(self) -> float:
        """Heading as the sensor reports it, unaffected by ``reset_heading`` (rad, (-pi, pi]):
        odometry reads this, so resetting the IMU never moves the pose."""
        return wrap_angle(self._raw_heading())

    @property
    def angular_velocity(self) -> float:
        """Yaw rate (rad/s, CCW positive)."""
        return self._raw_angular_velocity()

    @property
    def latency(self) -> float:
        """How old the current reading is (s): the time from the sensor's sample to now, as the
        hardware reports it (the FTC SDK's acquisition time); 0 when it does not say."""
        return self._raw_latency()

    def projected_raw_heading(self) -> float:
        """``raw_heading + angular_velocity * latency`` (rad, not wrapped after the projection):
        the raw heading brought forward by the reading's age at the measured yaw rate, what an
        odometry reads every loop (in one call rather than three property reads)."""
        heading = self._raw_heading()
        if type(heading) is not float or not _NEG_PI < heading <= _PI:  # else wrapped already
            heading = wrap_angle(heading)
        return heading + self._raw_angular_velocity() * self._raw_latency()

    def reset_heading(self, heading: float = 0.0) -> None:
        """Declare the current heading to be ``heading`` rad."""
        self._offset = self._raw_heading() - heading

    def _raw_latency(self) -> float:
        """Age of the current reading (s); override where the hardware reports it."""
        return 0.0

    @abstractmethod
    def _raw_heading(self) -> float:
        """Unwrapped or wrapped yaw as the hardware reports it (rad)."""

    @abstractmethod
    def _raw_angular_velocity(self) -> float:
        """Yaw rate as the hardware reports it (rad/s)."""
