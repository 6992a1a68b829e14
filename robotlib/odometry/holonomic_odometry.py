"""``HolonomicOdometry``: pose from three dead wheels (two parallel, one perpendicular), with the
heading from the wheels, an IMU, or both fused (``robotlib.odometry.heading``)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

from robotlib.clock import Clock
from robotlib.errors import ConfigError
from robotlib.geometry import Pose2d, _MovingPose
from robotlib.hardware.devices import Encoder, Imu
from robotlib.odometry._base import OdometryBase
from robotlib.odometry._checks import check_pose, check_supplier, raw_distance_of
from robotlib.odometry.heading import HeadingReading, imu_heading, refuse_heading, source_of
from robotlib.validation import finite, positive

_isfinite = math.isfinite

if TYPE_CHECKING:
    from robotlib.config.robot import ThreeWheelOdometryConfig
    from robotlib.hardware.hardware_map import HardwareMap

DistanceSupplier = Callable[[], float]
_ORIGIN = Pose2d()


class HolonomicOdometry(OdometryBase):
    """Three-dead-wheel odometry (FTCLib's ``HolonomicOdometry``), in the project frame.

    Wheels: ``left`` at y = +track_width/2 and ``right`` at y = -track_width/2, both rolling
    along +x; ``perpendicular`` at x = ``perpendicular_offset`` (signed, m along +x from the
    centre of rotation), rolling along +y. Each is a supplier of the wheel's rolled distance (m,
    any fixed origin). Per update, with the deltas dL, dR, dP since the last one::

        dtheta = (dR - dL) / track_width
        dx     = (dL + dR) / 2
        dy     = dP - perpendicular_offset * dtheta
        pose   = pose.exp(Twist2d(dx, dy, dtheta))

    which is exact when the motion between updates is a constant twist. ``reset_pose`` takes a
    fresh snapshot of the readings, so the pose never jumps (FTCLib's zeroes them instead).

    With an ``imu`` (an ``Imu``, or a supplier of heading in rad) and ``heading`` ``"imu"`` (the
    default when an imu is given) dtheta is the IMU's heading change instead; with ``"fused"`` it
    is the wheels' pulled toward the IMU with ``fusion_time_constant`` (s) on ``clock`` (default:
    the command scheduler's). The IMU's turn is multiplied by ``imu_scale`` (the true turn per
    radian it reads). See ``robotlib.odometry.heading``.
    """

    __slots__ = (
        "_left",
        "_right",
        "_perpendicular",
        "_track_width",
        "_offset",
        "_last_left",
        "_last_right",
        "_last_perpendicular",
        "_imu",
    )

    def __init__(
        self,
        left: DistanceSupplier,
        right: DistanceSupplier,
        perpendicular: DistanceSupplier,
        *,
        track_width: float,
        perpendicular_offset: float,
        initial_pose: Pose2d = _ORIGIN,
        imu: Imu | HeadingReading | None = None,
        heading: str | None = None,
        fusion_time_constant: float | None = None,
        clock: Clock | None = None,
        imu_scale: float = 1.0,
    ) -> None:
        name = "HolonomicOdometry"
        self._left = check_supplier(f"{name}: left", left)
        self._right = check_supplier(f"{name}: right", right)
        self._perpendicular = check_supplier(f"{name}: perpendicular", perpendicular)
        self._track_width = positive(f"{name}: track_width", track_width)
        self._offset = finite(f"{name}: perpendicular_offset", perpendicular_offset)
        self._imu = imu_heading(
            name,
            heading,
            imu,
            fusion_time_constant=fusion_time_constant,
            clock=clock,
            imu_scale=imu_scale,
        )
        self._moving = _MovingPose(_ORIGIN)
        self.reset_pose(check_pose(f"{name}: initial_pose", initial_pose))

    @classmethod
    def from_config(
        cls,
        config: ThreeWheelOdometryConfig,
        hardware_map: HardwareMap,
        initial_pose: Pose2d = _ORIGIN,
    ) -> HolonomicOdometry:
        """Odometry on the three ``Encoder``s a ``ThreeWheelOdometryConfig`` names, reading
        ``Encoder.raw_distance``, with the config's ``imu`` and ``heading`` source."""
        kind = getattr(config, "type", None)
        if kind != "three_wheel":
            raise ConfigError(
                f"odometry.type: HolonomicOdometry needs a three_wheel odometry, got {kind!r}"
            )
        left = hardware_map.get(Encoder, config.left)
        right = hardware_map.get(Encoder, config.right)
        perpendicular = hardware_map.get(Encoder, config.perpendicular)
        imu = None if config.imu is None else hardware_map.get(Imu, config.imu)
        return cls(
            raw_distance_of(left),
            raw_distance_of(right),
            raw_distance_of(perpendicular),
            track_width=config.track_width,
            perpendicular_offset=config.perpendicular_offset,
            initial_pose=initial_pose,
            imu=imu,
            heading=config.heading,
            fusion_time_constant=config.fusion_time_constant,
            imu_scale=config.imu_scale,
        )

    @property
    def track_width(self) -> float:
        """Distance between the two parallel wheels (m)."""
        return self._track_width

    @property
    def perpendicular_offset(self) -> float:
        """Position of the perpendicular wheel along +x from the centre of rotation (m)."""
        return self._offset

    @property
    def heading_source(self) -> str:
        """Where the heading comes from: ``"wheels"``, ``"imu"`` or ``"fused"``."""
        return source_of(self._imu)

    def _read(self) -> tuple[float, float, float]:
        left, right, perpendicular = self._left(), self._right(), self._perpendicular()
        _check_readings(left, right, perpendicular)
        return left, right, perpendicular

    def _advance(self) -> None:
        imu = self._imu
        heading = None if imu is None else imu.reading()
        self._move(self._left(), self._right(), self._perpendicular(), heading)

    def update_from_distances(
        self, left: float, right: float, perpendicular: float, heading: float | None = None
    ) -> Pose2d:
        """Update from absolute wheel readings (m, same origin as the suppliers') and, when this
        odometry has a heading sensor, its absolute ``heading`` reading (rad; required then,
        refused otherwise); for tests and custom sources. A NaN or infinite reading raises
        ``ValueError`` naming it and leaves the pose unchanged."""
        self._move(left, right, perpendicular, heading)
        return self._moving.pose()

    def _move(self, left: float, right: float, perpendicular: float, heading: float | None) -> None:
        if not (_isfinite(left) and _isfinite(right) and _isfinite(perpendicular)):
            _check_readings(left, right, perpendicular)  # raises its ValueError
        d_left = left - self._last_left
        d_right = right - self._last_right
        dtheta = (d_right - d_left) / self._track_width
        moving = self._moving
        if self._imu is None:
            refuse_heading("HolonomicOdometry", heading)
        else:
            dtheta = self._imu.step(moving.heading, dtheta, heading)
        moving.move(
            (d_left + d_right) * 0.5,  # / 2.0 exactly
            (perpendicular - self._last_perpendicular) - self._offset * dtheta,
            dtheta,
        )
        self._last_left, self._last_right, self._last_perpendicular = left, right, perpendicular

    def reset_pose(self, pose: Pose2d = _ORIGIN) -> None:
        """Declare the robot to be at ``pose`` now; the current readings become the reference,
        so wheel travel before this call does not move the new pose."""
        pose = check_pose("HolonomicOdometry.reset_pose: pose", pose)
        readings = self._read()
        if self._imu is not None:
            self._imu.reset(pose.heading)
        self._moving.set(pose)
        self._last_left, self._last_right, self._last_perpendicular = readings

    def __repr__(self) -> str:
        return (
            f"HolonomicOdometry(track_width={self._track_width!r}, "
            f"perpendicular_offset={self._offset!r}, heading from {self.heading_source}, "
            f"pose={self.pose!r})"
        )


def _check_readings(left: float, right: float, perpendicular: float) -> None:
    if not (math.isfinite(left) and math.isfinite(right) and math.isfinite(perpendicular)):
        for name, value in (("left", left), ("right", right), ("perpendicular", perpendicular)):
            finite(f"HolonomicOdometry: {name} wheel distance", value)
