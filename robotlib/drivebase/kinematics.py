"""Drive kinematics: chassis speeds <-> wheel tread speeds, as pure values.

Frame: +x forward, +y left, omega counter-clockwise positive. Wheel speeds are *linear* speeds
at the tread (m/s), positive when the wheel drives the robot forward. The same maps turn wheel
distance deltas (m) into a ``Twist2d`` for odometry, because they are linear.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

from robotlib.errors import InputError
from robotlib.geometry import ChassisSpeeds, Twist2d
from robotlib.validation import finite, positive

_new_tuple = tuple.__new__
_INF = math.inf


def _check_wheels(kind: str, wheels: tuple[float, ...], names: tuple[str, ...]) -> None:
    """Each wheel speed a finite number, else ``InputError`` naming it."""
    for name, value in zip(names, wheels, strict=True):
        if type(value) is not float or not math.isfinite(value):
            finite(f"{kind}: {name}", value)


def _desaturation_scale(kind: str, wheels: tuple[float, ...], max_speed: float) -> float:
    """The factor (<= 1) that brings the largest wheel magnitude down to ``max_speed``."""
    if not 0.0 < max_speed < math.inf:
        positive(f"{kind}.desaturate: max_speed", max_speed)
    largest = max(map(abs, wheels))
    if not math.isfinite(largest):
        raise InputError(f"{kind}.desaturate: wheel speeds must be finite, got {wheels!r}")
    return max_speed / largest if largest > max_speed else 1.0


class MecanumWheelSpeeds(NamedTuple):
    """Tread speeds of the four mecanum wheels (m/s, positive drives the robot forward).

    Also used for wheel distance deltas (m) when fed to ``MecanumKinematics.to_twist``.
    """

    front_left: float = 0.0
    front_right: float = 0.0
    back_left: float = 0.0
    back_right: float = 0.0

    def desaturate(self, max_speed: float) -> MecanumWheelSpeeds:
        """All four scaled by one factor so none exceeds ``max_speed`` (m/s, > 0).

        One common factor keeps the direction of the chassis velocity and the ratio of
        translation to rotation. Speeds already within the limit are returned unchanged.
        """
        fl, fr, bl, br = self
        if 0.0 < max_speed < _INF and (  # every wheel within (a NaN is not)
            -max_speed <= fl <= max_speed
            and -max_speed <= fr <= max_speed
            and -max_speed <= bl <= max_speed
            and -max_speed <= br <= max_speed
        ):
            return self
        scale = _desaturation_scale("MecanumWheelSpeeds", self, max_speed)
        if scale == 1.0:
            return self
        return MecanumWheelSpeeds(fl * scale, fr * scale, bl * scale, br * scale)


class DifferentialWheelSpeeds(NamedTuple):
    """Tread speeds of the left and right sides (m/s, positive drives the robot forward).

    Also used for wheel distance deltas (m) when fed to ``DifferentialKinematics.to_twist``.
    """

    left: float = 0.0
    right: float = 0.0

    def desaturate(self, max_speed: float) -> DifferentialWheelSpeeds:
        """Both sides scaled by one factor so neither exceeds ``max_speed`` (m/s, > 0); keeps
        the turning radius. Speeds already within the limit are returned unchanged."""
        left, right = self
        if 0.0 < max_speed < _INF and (  # both sides within (a NaN is not)
            -max_speed <= left <= max_speed and -max_speed <= right <= max_speed
        ):
            return self
        scale = _desaturation_scale("DifferentialWheelSpeeds", self, max_speed)
        if scale == 1.0:
            return self
        return DifferentialWheelSpeeds(self.left * scale, self.right * scale)


@dataclass(frozen=True, slots=True)
class MecanumKinematics:
    """Kinematics of a four-wheel mecanum drive with X-arranged rollers (an X seen from above).

    ``track_width`` (m) is between the left and right wheel contact points, ``wheelbase`` (m)
    between front and back. With ``k = (track_width + wheelbase) / 2``::

        front_left  = vx - vy - k omega        front_right = vx + vy + k omega
        back_left   = vx + vy - k omega        back_right  = vx - vy + k omega

    so a pure strafe left (+vy) drives front-left and back-right backward, and a CCW spin drives
    the right wheels forward.
    """

    track_width: float
    wheelbase: float
    k: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        track_width = positive("MecanumKinematics: track_width", self.track_width)
        wheelbase = positive("MecanumKinematics: wheelbase", self.wheelbase)
        object.__setattr__(self, "track_width", track_width)
        object.__setattr__(self, "wheelbase", wheelbase)
        object.__setattr__(self, "k", (track_width + wheelbase) / 2.0)

    def to_wheel_speeds(self, speeds: ChassisSpeeds) -> MecanumWheelSpeeds:
        """Wheel tread speeds (m/s) for robot-frame chassis ``speeds``."""
        return _new_tuple(MecanumWheelSpeeds, self._wheel_values(speeds))

    def _wheel_values(self, speeds: ChassisSpeeds) -> tuple[float, float, float, float]:
        """``to_wheel_speeds`` as a plain tuple, for a drive's every loop (a NamedTuple costs
        more to build than the arithmetic)."""
        vx, vy, omega = speeds._vx, speeds._vy, speeds._omega
        turn = self.k * omega
        return vx - vy - turn, vx + vy + turn, vx + vy - turn, vx - vy + turn

    def to_chassis_speeds(self, wheels: MecanumWheelSpeeds) -> ChassisSpeeds:
        """Robot-frame chassis speeds from wheel tread speeds (m/s): the least-squares inverse
        of ``to_wheel_speeds`` (exact when the wheels agree with some chassis motion)."""
        _check_wheels("mecanum wheel speeds", wheels, MecanumWheelSpeeds._fields)
        fl, fr, bl, br = wheels
        return ChassisSpeeds(
            (fl + fr + bl + br) / 4.0,
            (-fl + fr + bl - br) / 4.0,
            (-fl + fr - bl + br) / (4.0 * self.k),
        )

    def to_twist(self, deltas: MecanumWheelSpeeds) -> Twist2d:
        """The robot-frame twist from wheel distance deltas (m) over one step, taking the motion
        as a constant twist over that step."""
        dx, dy, dtheta = self.to_chassis_speeds(deltas)
        return Twist2d(dx, dy, dtheta)


@dataclass(frozen=True, slots=True)
class DifferentialKinematics:
    """Kinematics of a differential (tank / skid-steer) drive, ``track_width`` (m) between the
    left and right wheel contact lines::

        left = vx - omega * track_width / 2        right = vx + omega * track_width / 2

    A differential drive cannot strafe: as in WPILib, ``to_wheel_speeds`` ignores ``vy``.
    """

    track_width: float

    def __post_init__(self) -> None:
        track_width = positive("DifferentialKinematics: track_width", self.track_width)
        object.__setattr__(self, "track_width", track_width)

    def to_wheel_speeds(self, speeds: ChassisSpeeds) -> DifferentialWheelSpeeds:
        """Side tread speeds (m/s) for robot-frame chassis ``speeds`` (``vy`` is ignored)."""
        return _new_tuple(DifferentialWheelSpeeds, self._wheel_values(speeds))

    def _wheel_values(self, speeds: ChassisSpeeds) -> tuple[float, float]:
        """``to_wheel_speeds`` as a plain tuple, for a drive's every loop."""
        vx, omega = speeds._vx, speeds._omega
        turn = omega * self.track_width / 2.0
        return vx - turn, vx + turn

    def to_chassis_speeds(self, wheels: DifferentialWheelSpeeds) -> ChassisSpeeds:
        """Robot-frame chassis speeds from side tread speeds (m/s); ``vy`` is always 0."""
        _check_wheels("differential wheel speeds", wheels, DifferentialWheelSpeeds._fields)
        left, right = wheels
        return ChassisSpeeds((left + right) / 2.0, 0.0, (right - left) / self.track_width)

    def to_twist(self, deltas: DifferentialWheelSpeeds) -> Twist2d:
        """The robot-frame twist from side distance deltas (m) over one step."""
        dx, _, dtheta = self.to_chassis_speeds(deltas)
        return Twist2d(dx, 0.0, dtheta)
