"""``Drivebase``: what mecanum and differential drive subsystems share.

Frame: robot frame, +x forward, +y left, omega counter-clockwise positive; SI units. Wheel
speeds are tread speeds (m/s); motors are commanded at the wheel shaft in rad/s
(``speed / wheel_radius``) or as a normalised power in [-1, 1].
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from typing import ClassVar, Generic, Protocol, Self, TypeVar

from robotlib.command import Subsystem
from robotlib.drivebase.kinematics import DifferentialWheelSpeeds, MecanumWheelSpeeds
from robotlib.drivebase.motion_limits import MotionLimits, default_limits, drive_capability
from robotlib.errors import InputError
from robotlib.geometry import ChassisSpeeds
from robotlib.hardware.devices import Motor
from robotlib.validation import positive

W = TypeVar("W", MecanumWheelSpeeds, DifferentialWheelSpeeds)


class _Kinematics(Protocol[W]):
    def to_wheel_speeds(self, speeds: ChassisSpeeds) -> W: ...

    def to_chassis_speeds(self, wheels: W) -> ChassisSpeeds: ...


class Drivebase(Subsystem, Generic[W]):
    """A drive subsystem over ``Motor``s, one per entry of its wheel-speed tuple ``W``.

    ``drive(speeds)`` takes robot-frame ``ChassisSpeeds`` (m/s, rad/s), turns them into wheel
    speeds, scales them all down together so none exceeds ``max_wheel_speed`` (which keeps the
    direction of motion), and commands each motor ``speed / wheel_radius`` rad/s. Motor
    inversion is the motor's business (``Motor.inverted``).

    ``commanded_speeds`` is what the motors were last told, as chassis speeds: after ``drive()``
    the desaturated speeds (without the ``vy`` a differential drive cannot do); after a power
    command the speeds the normalised powers stand for, taking power 1 as ``max_speed``.
    ``log_values()`` reports it as ``cmd_vx``, ``cmd_vy`` (m/s) and ``cmd_omega`` (rad/s). When
    the motors were commanded behind the drive's back (stopped when the run ended, set one by
    one), it is what they now stand for.

    ``limits`` (``MotionLimits``) is what path followers keep to; by default ``HEADROOM`` (80 %)
    of what the motors can do in every direction (``max_wheel_speed``, divided by sqrt(2) for a
    holonomic drive, whose diagonal needs that much more wheel speed) and of ``max_angular_speed``.
    Limits given above what the motors can do raise ``InputError``.
    """

    #: Whether the drive can move sideways (``vy``); set by each drivebase type.
    holonomic: ClassVar[bool]

    def __init__(
        self,
        motors: Sequence[Motor],
        wheel_type: type[W],
        kinematics: _Kinematics[W],
        *,
        wheel_radius: float,
        max_wheel_speed: float | None = None,
        limits: MotionLimits | None = None,
    ) -> None:
        super().__init__()
        name = type(self).__name__
        for role, motor in zip(wheel_type._fields, motors, strict=True):
            if not isinstance(motor, Motor):
                raise InputError(f"{name}: {role} must be a Motor, got {motor!r}")
        if len({id(m) for m in motors}) != len(motors):
            raise InputError(f"{name}: each wheel needs its own motor, got {list(motors)}")
        self._motors = tuple(motors)
        self._wheel_indices = range(len(self._motors))
        self._wheel_type = wheel_type
        self._kinematics = kinematics
        # the wheel speeds of every drive() as a plain tuple: robotlib's kinematics build them
        # without the NamedTuple
        self._wheel_values: Callable[[ChassisSpeeds], tuple[float, ...]] = getattr(
            kinematics, "_wheel_values", kinematics.to_wheel_speeds
        )
        self._strafes = self.holonomic
        self._wheel_radius = positive(f"{name}: wheel_radius", wheel_radius)
        self._inverse_radius = 1.0 / self._wheel_radius
        self._max_speed = min(m.max_velocity for m in motors) * self._wheel_radius
        if max_wheel_speed is None:
            self._max_wheel_speed = self._max_speed
        else:
            self._max_wheel_speed = positive(f"{name}: max_wheel_speed", max_wheel_speed)
            if self._max_wheel_speed > self._max_speed:
                raise InputError(
                    f"{name}: max_wheel_speed {max_wheel_speed!r} m/s is above what the slowest "
                    f"motor can do ({self._max_speed!r} m/s); motors would clip one by one"
                )
        # The wheel that moves fastest in a pure spin sets the top rotation rate.
        spin = kinematics.to_wheel_speeds(ChassisSpeeds(0.0, 0.0, 1.0))
        spin_factor = max(abs(w) for w in spin)
        self._max_angular_speed = self._max_speed / spin_factor
        self._spin_factor = spin_factor
        self._limits = default_limits(self._max_wheel_speed, spin_factor, self.holonomic)
        if limits is not None:
            self.limits = limits
        self._commanded = ChassisSpeeds()
        #: The motor commands that ``_commanded`` stands for.
        self._sent = [0.0] * len(self._motors)

    # ------------------------------------------------------------------------------ geometry

    @property
    def kinematics(self) -> _Kinematics[W]:
        """The kinematics object (pure geometry) this drive uses."""
        return self._kinematics

    @property
    def motors(self) -> tuple[Motor, ...]:
        """The motors, in the order of the wheel-speed tuple's fields."""
        return self._motors

    @property
    def wheel_radius(self) -> float:
        """Drive wheel radius (m)."""
        return self._wheel_radius

    @property
    def max_speed(self) -> float:
        """Top tread speed (m/s): the slowest motor's ``max_velocity`` times the wheel radius."""
        return self._max_speed

    @property
    def max_wheel_speed(self) -> float:
        """The tread speed (m/s) ``drive()`` desaturates to; ``max_speed`` unless set lower."""
        return self._max_wheel_speed

    @property
    def max_angular_speed(self) -> float:
        """Top rotation rate in place (rad/s) with every wheel at ``max_speed``."""
        return self._max_angular_speed

    @property
    def limits(self) -> MotionLimits:
        """The motion limits path followers keep to on this drive (see the class docstring)."""
        return self._limits

    @limits.setter
    def limits(self, limits: MotionLimits) -> None:
        name = type(self).__name__
        if not isinstance(limits, MotionLimits):
            raise InputError(f"{name}: limits must be a MotionLimits, got {limits!r}")
        speed, spin = drive_capability(self._max_wheel_speed, self._spin_factor, self.holonomic)
        if limits.max_speed > speed * (1.0 + 1e-9):
            raise InputError(
                f"{name}: limits.max_speed {limits.max_speed!r} m/s is above what the motors can "
                f"do in every direction ({speed:.4g} m/s)"
            )
        if limits.max_angular_speed > spin * (1.0 + 1e-9):
            raise InputError(
                f"{name}: limits.max_angular_speed {limits.max_angular_speed!r} rad/s is above "
                f"what the motors can do ({spin:.4g} rad/s)"
            )
        self._limits = limits

    def with_config_limits(self, overrides: Mapping[str, float]) -> Self:
        """This drive with the limits a robot config's drivebase section sets (the rest keep
        their defaults); returns ``self``."""
        if overrides:
            self.limits = replace(self._limits, **overrides)
        return self

    # ------------------------------------------------------------------------------ commands

    def drive(self, speeds: ChassisSpeeds) -> None:
        """Drive at robot-frame ``speeds`` (m/s, rad/s), desaturated to ``max_wheel_speed``.

        NaN or infinite components, or speeds so large their wheel speeds overflow, raise
        ``InputError`` naming this method and leave the motors untouched.
        """
        wheels = self._wheel_values(speeds)
        high = self._max_wheel_speed
        low = -high
        within = True
        for wheel in wheels:
            if not low <= wheel <= high:  # over the limit, or NaN
                asked = self._wheel_type(*wheels)
                wheels = self._desaturated(speeds, asked)
                within = wheels is asked
                break
        inverse_radius = self._inverse_radius
        motors, sent = self._motors, []
        # indexed: a zip() costs as much to build as half a motor command (one wheel per motor)
        for i in self._wheel_indices:
            motor = motors[i]
            motor.set_velocity(wheels[i] * inverse_radius)
            sent.append(motor.command)  # as the motor took it (clamped)
        if within and (self._strafes or speeds._vy == 0.0):
            self._commanded = speeds
        else:
            self._commanded = self._kinematics.to_chassis_speeds(self._wheel_type(*wheels))
        self._sent = sent

    def _desaturated(self, speeds: ChassisSpeeds, asked: W) -> W:
        """The wheel speeds ``asked`` for ``speeds`` scaled down together to ``max_wheel_speed``;
        an ``InputError`` naming ``drive`` when they overflowed."""
        try:
            return asked.desaturate(self._max_wheel_speed)
        except InputError:  # finite speeds so large that the wheel speeds overflow
            raise InputError(
                f"{type(self).__name__}.drive: {speeds!r} is out of range (wheel speeds {asked!r})"
            ) from None

    def stop(self) -> None:
        """Command zero power to every motor."""
        for motor in self._motors:
            motor.stop()
        self._commanded = ChassisSpeeds()
        self._sent = [0.0] * len(self._motors)

    def _apply_powers(self, powers: tuple[float, ...]) -> None:
        """Send normalised ``powers`` (one per motor) after scaling them together so that none
        exceeds 1; record the chassis speeds they stand for."""
        largest = max(abs(p) for p in powers)
        if largest > 1.0:
            powers = tuple(p / largest for p in powers)
        for motor, power in zip(self._motors, powers, strict=True):
            motor.set_power(power)
        top = self._max_speed
        self._commanded = self._kinematics.to_chassis_speeds(
            self._wheel_type(*(p * top for p in powers))
        )
        self._sent = [motor.command for motor in self._motors]

    # ------------------------------------------------------------------------------ readings

    @property
    def wheel_speeds(self) -> W:
        """Measured tread speeds (m/s) from the motors' velocities."""
        radius = self._wheel_radius
        return self._wheel_type(*(motor.velocity * radius for motor in self._motors))

    @property
    def chassis_speeds(self) -> ChassisSpeeds:
        """Measured robot-frame speeds (m/s, rad/s) through the forward kinematics."""
        return self._kinematics.to_chassis_speeds(self.wheel_speeds)

    @property
    def commanded_speeds(self) -> ChassisSpeeds:
        """The robot-frame speeds the motors are commanded to (zero after ``stop()`` and once
        the run has stopped the motors)."""
        return self._current_commanded()

    def _current_commanded(self) -> ChassisSpeeds:
        """``commanded_speeds``, taking the motors' commands first if they changed behind the
        drive's back (a plain loop: a list comprehension costs twice as much, every loop)."""
        motors, sent = self._motors, self._sent
        for i in self._wheel_indices:
            if motors[i].command != sent[i]:
                self._take_motor_commands()
                break
        return self._commanded

    def _take_motor_commands(self) -> None:
        """The motors were commanded behind the drive's back: ``commanded_speeds`` becomes what
        they now stand for."""
        motors, radius = self._motors, self._wheel_radius
        wheels = self._wheel_type(*(m.commanded_velocity * radius for m in motors))
        self._commanded = self._kinematics.to_chassis_speeds(wheels)
        self._sent = [motor.command for motor in motors]

    def log_values(self) -> Mapping[str, float]:
        """The commanded speeds: ``cmd_vx``, ``cmd_vy`` (m/s), ``cmd_omega`` (rad/s)."""
        commanded = self._current_commanded()  # logged every loop: no property call
        return {"cmd_vx": commanded._vx, "cmd_vy": commanded._vy, "cmd_omega": commanded._omega}

    def log_units(self) -> Mapping[str, str]:
        return {"cmd_vx": "m/s", "cmd_vy": "m/s", "cmd_omega": "rad/s"}
