"""``DifferentialOdometry``: pose from a left and a right wheel, optionally an IMU heading."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

from robotlib.errors import ConfigError, InputError
from robotlib.geometry import Pose2d, Rotation2d, Twist2d
from robotlib.hardware.devices import Device, Encoder, Imu, Motor
from robotlib.odometry._checks import check_pose, check_supplier
from robotlib.validation import finite, positive

if TYPE_CHECKING:
    from robotlib.config.robot import OdometryConfig
    from robotlib.hardware.hardware_map import HardwareMap

DistanceSupplier = Callable[[], float]
HeadingSupplier = Callable[[], float]
_ORIGIN = Pose2d()


class DifferentialOdometry:
    """Odometry for a drive that cannot strafe: a ``left`` wheel at y = +track_width/2 and a
    ``right`` wheel at y = -track_width/2, each a supplier of rolled distance (m).

    Per update, with deltas dL, dR: ``dx = (dL + dR) / 2`` and
    ``dtheta = (dR - dL) / track_width``, applied as ``pose.exp(Twist2d(dx, 0, dtheta))``.

    With a ``heading`` supplier (rad, CCW positive, e.g. ``lambda: imu.heading``) the heading
    comes from it instead: dtheta is the wrapped change in that reading, and the pose's heading
    is set to the reading plus an offset chosen at construction and at ``reset_pose``, so
    resetting never makes the pose jump whatever the sensor reads.
    """

    __slots__ = (
        "_left",
        "_right",
        "_heading",
        "_track_width",
        "_pose",
        "_last_left",
        "_last_right",
        "_heading_offset",
    )

    def __init__(
        self,
        left: DistanceSupplier,
        right: DistanceSupplier,
        *,
        track_width: float,
        heading: HeadingSupplier | None = None,
        initial_pose: Pose2d = _ORIGIN,
    ) -> None:
        name = "DifferentialOdometry"
        self._left = check_supplier(f"{name}: left", left)
        self._right = check_supplier(f"{name}: right", right)
        self._heading = None if heading is None else check_supplier(f"{name}: heading", heading)
        self._track_width = positive(f"{name}: track_width", track_width)
        self._heading_offset = Rotation2d()
        self._pose = _ORIGIN
        self.reset_pose(check_pose(f"{name}: initial_pose", initial_pose))

    @classmethod
    def from_config(
        cls,
        config: OdometryConfig,
        hardware_map: HardwareMap,
        wheel_radius: float | None = None,
        initial_pose: Pose2d = _ORIGIN,
    ) -> DifferentialOdometry:
        """Odometry on the wheels a ``DifferentialOdometryConfig`` names.

        A wheel that is an ``Encoder`` reads ``Encoder.distance``; one that is a ``Motor`` (the
        drive motor's own encoder) reads ``motor.position * wheel_radius``, so ``wheel_radius``
        (m, the drivebase's) is then required. The config's ``imu``, if any, supplies heading.
        """
        kind = getattr(config, "type", None)
        if kind != "differential" or not hasattr(config, "imu"):
            raise ConfigError(
                f"odometry.type: DifferentialOdometry needs a differential odometry config, "
                f"got {kind!r}"
            )
        radius = None if wheel_radius is None else positive("wheel_radius", wheel_radius)
        left = _distance_supplier(hardware_map, "left", config.left, radius)
        right = _distance_supplier(hardware_map, "right", config.right, radius)
        heading: HeadingSupplier | None = None
        if config.imu is not None:  # type: ignore[union-attr]
            imu = hardware_map.get(Imu, config.imu)  # type: ignore[union-attr]
            heading = lambda: imu.heading  # noqa: E731
        return cls(
            left, right, track_width=config.track_width, heading=heading, initial_pose=initial_pose
        )

    @property
    def track_width(self) -> float:
        """Distance between the left and right wheels (m)."""
        return self._track_width

    @property
    def uses_heading_sensor(self) -> bool:
        """True when the heading comes from a heading supplier rather than the wheels."""
        return self._heading is not None

    @property
    def pose(self) -> Pose2d:
        """The estimated field pose after the last update."""
        return self._pose

    def update(self) -> Pose2d:
        """Read the wheels (and heading), move the pose by the motion since the last update."""
        heading = None if self._heading is None else self._heading()
        return self.update_from_distances(self._left(), self._right(), heading)

    def update_from_distances(
        self, left: float, right: float, heading: float | None = None
    ) -> Pose2d:
        """Update from absolute wheel readings (m, same origin as the suppliers') and, when this
        odometry has a heading supplier, an absolute ``heading`` reading (rad; required then,
        refused otherwise). NaN raises ``ValueError`` and leaves the pose unchanged."""
        if not (math.isfinite(left) and math.isfinite(right)):
            finite("DifferentialOdometry: left wheel distance", left)
            finite("DifferentialOdometry: right wheel distance", right)
        d_left = left - self._last_left
        d_right = right - self._last_right
        dx = (d_left + d_right) / 2.0
        if self._heading is None:
            if heading is not None:
                raise InputError(
                    "DifferentialOdometry: got a heading reading, but this odometry takes its "
                    "heading from the wheels (construct it with heading=... to use one)"
                )
            self._pose = self._pose.exp(Twist2d(dx, 0.0, (d_right - d_left) / self._track_width))
        else:
            if heading is None:
                raise InputError(
                    "DifferentialOdometry: this odometry has a heading supplier; "
                    "update_from_distances needs its heading reading too"
                )
            reading = finite("DifferentialOdometry: heading", heading)
            angle = Rotation2d(reading).rotate_by(self._heading_offset)
            dtheta = angle.rotate_by(-self._pose.rotation).radians
            moved = self._pose.exp(Twist2d(dx, 0.0, dtheta))
            self._pose = Pose2d.from_parts(moved.translation, angle)
        self._last_left, self._last_right = left, right
        return self._pose

    def reset_pose(self, pose: Pose2d = _ORIGIN) -> None:
        """Declare the robot to be at ``pose`` now; the current wheel (and heading) readings
        become the reference, so the pose does not jump."""
        pose = check_pose("DifferentialOdometry.reset_pose: pose", pose)
        left, right = self._left(), self._right()
        finite("DifferentialOdometry: left wheel distance", left)
        finite("DifferentialOdometry: right wheel distance", right)
        if self._heading is not None:
            reading = Rotation2d(finite("DifferentialOdometry: heading", self._heading()))
            self._heading_offset = pose.rotation.rotate_by(-reading)
        self._pose = pose
        self._last_left, self._last_right = left, right

    def __repr__(self) -> str:
        source = "sensor" if self._heading is not None else "wheels"
        return (
            f"DifferentialOdometry(track_width={self._track_width!r}, heading from {source}, "
            f"pose={self._pose!r})"
        )


def _distance_supplier(
    hardware_map: HardwareMap, role: str, name: str, wheel_radius: float | None
) -> DistanceSupplier:
    """A distance supplier (m) for the encoder or drive motor called ``name``."""
    device = hardware_map.get(Device, name)
    if isinstance(device, Encoder):
        encoder = device
        return lambda: encoder.distance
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
