"""``DifferentialOdometry``: pose from a left and a right wheel, optionally an IMU heading."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

from robotlib.clock import Clock
from robotlib.errors import ConfigError, InputError
from robotlib.geometry import Pose2d, _MovingPose
from robotlib.hardware.devices import Device, Encoder, Imu, Motor
from robotlib.odometry._base import OdometryBase
from robotlib.odometry._checks import check_pose, check_supplier, raw_distance_of
from robotlib.odometry.heading import (
    IMU,
    HeadingReading,
    imu_heading,
    refuse_heading,
    source_of,
)
from robotlib.validation import finite, positive

if TYPE_CHECKING:
    from robotlib.config.robot import DifferentialOdometryConfig
    from robotlib.hardware.hardware_map import HardwareMap

DistanceSupplier = Callable[[], float]
_ORIGIN = Pose2d()


class DifferentialOdometry(OdometryBase):
    """Odometry for a drive that cannot strafe: a ``left`` wheel at y = +track_width/2 and a
    ``right`` wheel at y = -track_width/2, each a supplier of rolled distance (m).

    Per update, with deltas dL, dR: ``dx = (dL + dR) / 2`` and
    ``dtheta = (dR - dL) / track_width``, applied as ``pose.exp(Twist2d(dx, 0, dtheta))``.

    With an ``imu`` (an ``Imu``, or a supplier of heading in rad, CCW) and ``heading`` ``"imu"``
    (the default when an imu is given) dtheta is the IMU's heading change instead; with
    ``"fused"`` it is the wheels' pulled toward the IMU with ``fusion_time_constant`` (s) on
    ``clock`` (default: the command scheduler's), the IMU's turn multiplied by ``imu_scale``;
    see ``robotlib.odometry.heading``. Resetting
    never makes the pose jump, whatever the sensor reads. (``heading=<supplier>``, the older
    spelling, still means ``imu=<supplier>``.)
    """

    __slots__ = ("_left", "_right", "_imu", "_track_width", "_last_left", "_last_right")

    def __init__(
        self,
        left: DistanceSupplier,
        right: DistanceSupplier,
        *,
        track_width: float,
        imu: Imu | HeadingReading | None = None,
        heading: str | HeadingReading | None = None,
        fusion_time_constant: float | None = None,
        clock: Clock | None = None,
        initial_pose: Pose2d = _ORIGIN,
        imu_scale: float = 1.0,
    ) -> None:
        name = "DifferentialOdometry"
        self._left = check_supplier(f"{name}: left", left)
        self._right = check_supplier(f"{name}: right", right)
        self._track_width = positive(f"{name}: track_width", track_width)
        if callable(heading):
            if imu is not None:
                raise InputError(f"{name}: give the heading sensor once, as imu=...")
            imu, heading = heading, IMU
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
        config: DifferentialOdometryConfig,
        hardware_map: HardwareMap,
        wheel_radius: float | None = None,
        initial_pose: Pose2d = _ORIGIN,
    ) -> DifferentialOdometry:
        """Odometry on the wheels a ``DifferentialOdometryConfig`` names.

        A wheel that is an ``Encoder`` reads ``Encoder.raw_distance``; one that is a ``Motor``
        (the drive motor's own encoder) reads ``motor.position * wheel_radius``, so
        ``wheel_radius`` (m, the drivebase's) is then required. The config's ``imu`` and
        ``heading`` say where the heading comes from.
        """
        if config.type != "differential":
            raise ConfigError(
                f"odometry.type: DifferentialOdometry needs a differential odometry config, "
                f"got {config.type!r}"
            )
        radius = None if wheel_radius is None else positive("wheel_radius", wheel_radius)
        left = _distance_supplier(hardware_map, "left", config.left, radius)
        right = _distance_supplier(hardware_map, "right", config.right, radius)
        imu = None if config.imu is None else hardware_map.get(Imu, config.imu)
        return cls(
            left,
            right,
            track_width=config.track_width,
            imu=imu,
            heading=config.heading,
            fusion_time_constant=config.fusion_time_constant,
            imu_scale=config.imu_scale,
            initial_pose=initial_pose,
        )

    @property
    def track_width(self) -> float:
        """Distance between the left and right wheels (m)."""
        return self._track_width

    @property
    def heading_source(self) -> str:
        """Where the heading comes from: ``"wheels"``, ``"imu"`` or ``"fused"``."""
        return source_of(self._imu)

    @property
    def uses_heading_sensor(self) -> bool:
        """True when the heading comes (at least partly) from a sensor rather than the wheels."""
        return self._imu is not None

    def _advance(self) -> None:
        imu = self._imu
        heading = None if imu is None else imu.reading()
        self._move(self._left(), self._right(), heading)

    def update_from_distances(
        self, left: float, right: float, heading: float | None = None
    ) -> Pose2d:
        """Update from absolute wheel readings (m, same origin as the suppliers') and, when this
        odometry has a heading sensor, its absolute ``heading`` reading (rad; required then,
        refused otherwise). NaN raises ``ValueError`` and leaves the pose unchanged."""
        self._move(left, right, heading)
        return self._moving.pose()

    def _move(self, left: float, right: float, heading: float | None) -> None:
        if not (math.isfinite(left) and math.isfinite(right)):
            finite("DifferentialOdometry: left wheel distance", left)
            finite("DifferentialOdometry: right wheel distance", right)
        d_left = left - self._last_left
        d_right = right - self._last_right
        dtheta = (d_right - d_left) / self._track_width
        moving = self._moving
        if self._imu is None:
            refuse_heading("DifferentialOdometry", heading)
        else:
            dtheta = self._imu.step(moving.heading, dtheta, heading)
        moving.move((d_left + d_right) / 2.0, 0.0, dtheta)
        self._last_left, self._last_right = left, right

    def reset_pose(self, pose: Pose2d = _ORIGIN) -> None:
        """Declare the robot to be at ``pose`` now; the current wheel (and heading) readings
        become the reference, so the pose does not jump."""
        pose = check_pose("DifferentialOdometry.reset_pose: pose", pose)
        left, right = self._left(), self._right()
        finite("DifferentialOdometry: left wheel distance", left)
        finite("DifferentialOdometry: right wheel distance", right)
        if self._imu is not None:
            self._imu.reset(pose.heading)
        self._moving.set(pose)
        self._last_left, self._last_right = left, right

    def __repr__(self) -> str:
        return (
            f"DifferentialOdometry(track_width={self._track_width!r}, heading from "
            f"{self.heading_source}, pose={self.pose!r})"
        )


def _distance_supplier(
    hardware_map: HardwareMap, role: str, name: str, wheel_radius: float | None
) -> DistanceSupplier:
    """A distance supplier (m) for the encoder or drive motor called ``name``."""
    device = hardware_map.get(Device, name)
    if isinstance(device, Encoder):
        return raw_distance_of(device)
    if isinstance(device, Motor):
        if wheel_radius is None:
            raise ConfigError(
                f"odometry.{role}: {name!r} is a motor; reading its distance needs the drive "
                "wheel_radius (pass wheel_radius=...)"
            )
        motor = device
        return lambda: motor.position * wheel_radius
    raise ConfigError(
        f"odometry.{role}: {name!r} is a {type(device).__name__}, not an Encoder or Motor"
    )
