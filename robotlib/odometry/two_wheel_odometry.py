"""``TwoWheelOdometry``: pose from one parallel and one perpendicular dead wheel and an IMU."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

from robotlib.errors import ConfigError
from robotlib.geometry import Pose2d, _MovingPose
from robotlib.hardware.devices import Encoder, Imu
from robotlib.odometry._base import OdometryBase
from robotlib.odometry._checks import check_pose, check_supplier, raw_distance_of
from robotlib.odometry.heading import IMU, HeadingReading, ImuHeading, heading_reading
from robotlib.validation import finite

if TYPE_CHECKING:
    from robotlib.config.robot import TwoWheelOdometryConfig
    from robotlib.hardware.hardware_map import HardwareMap

DistanceSupplier = Callable[[], float]
_ORIGIN = Pose2d()


class TwoWheelOdometry(OdometryBase):
    """Two-dead-wheel odometry with the heading from an IMU, as Road Runner's two-wheel localiser.

    Wheels: ``parallel`` at y = ``parallel_offset`` (signed, m toward +y from the centre of
    rotation), rolling along +x; ``perpendicular`` at x = ``perpendicular_offset`` (signed, m
    along +x), rolling along +y. Each is a supplier of the wheel's rolled distance (m). ``imu`` is
    an ``Imu`` or a supplier of heading (rad, CCW). Per update, with the deltas dA (parallel), dP
    (perpendicular) and the IMU's heading change dtheta::

        dx   = dA + parallel_offset * dtheta
        dy   = dP - perpendicular_offset * dtheta
        pose = pose.exp(Twist2d(dx, dy, dtheta))

    (a wheel off the centre of rotation also rolls while the robot turns in place; those terms
    take that out); the IMU's turn is multiplied by ``imu_scale`` (the true turn per radian it
    reads). ``reset_pose`` re-references every reading, so the pose never jumps.
    """

    __slots__ = (
        "_parallel",
        "_perpendicular",
        "_imu",
        "_parallel_offset",
        "_perpendicular_offset",
        "_last_parallel",
        "_last_perpendicular",
    )

    def __init__(
        self,
        parallel: DistanceSupplier,
        perpendicular: DistanceSupplier,
        imu: Imu | HeadingReading,
        *,
        parallel_offset: float,
        perpendicular_offset: float,
        initial_pose: Pose2d = _ORIGIN,
        imu_scale: float = 1.0,
    ) -> None:
        name = "TwoWheelOdometry"
        self._parallel = check_supplier(f"{name}: parallel", parallel)
        self._perpendicular = check_supplier(f"{name}: perpendicular", perpendicular)
        self._imu = ImuHeading(name, IMU, heading_reading(name, imu), imu_scale=imu_scale)
        self._parallel_offset = finite(f"{name}: parallel_offset", parallel_offset)
        self._perpendicular_offset = finite(f"{name}: perpendicular_offset", perpendicular_offset)
        self._moving = _MovingPose(_ORIGIN)
        self.reset_pose(check_pose(f"{name}: initial_pose", initial_pose))

    @classmethod
    def from_config(
        cls,
        config: TwoWheelOdometryConfig,
        hardware_map: HardwareMap,
        initial_pose: Pose2d = _ORIGIN,
    ) -> TwoWheelOdometry:
        """Odometry on the two ``Encoder``s and the ``Imu`` a ``TwoWheelOdometryConfig`` names,
        reading ``Encoder.raw_distance`` and the IMU's latency-corrected raw heading."""
        if config.type != "two_wheel":
            raise ConfigError(
                f"odometry.type: TwoWheelOdometry needs a two_wheel odometry, got {config.type!r}"
            )
        parallel = hardware_map.get(Encoder, config.parallel)
        perpendicular = hardware_map.get(Encoder, config.perpendicular)
        return cls(
            raw_distance_of(parallel),
            raw_distance_of(perpendicular),
            hardware_map.get(Imu, config.imu),
            parallel_offset=config.parallel_offset,
            perpendicular_offset=config.perpendicular_offset,
            initial_pose=initial_pose,
            imu_scale=config.imu_scale,
        )

    @property
    def parallel_offset(self) -> float:
        """Position of the parallel wheel along +y from the centre of rotation (m)."""
        return self._parallel_offset

    @property
    def perpendicular_offset(self) -> float:
        """Position of the perpendicular wheel along +x from the centre of rotation (m)."""
        return self._perpendicular_offset

    @property
    def heading_source(self) -> str:
        """Always ``"imu"``: two dead wheels cannot tell a turn from a strafe."""
        return IMU

    def _advance(self) -> None:
        self._move(self._parallel(), self._perpendicular(), self._imu.reading())

    def update_from_distances(
        self, parallel: float, perpendicular: float, heading: float
    ) -> Pose2d:
        """Update from absolute readings: wheel distances (m, the suppliers' origin) and the
        IMU's heading (rad, its own origin). NaN raises ``ValueError`` naming the reading and
        leaves the pose unchanged."""
        self._move(parallel, perpendicular, heading)
        return self._moving.pose()

    def _move(self, parallel: float, perpendicular: float, heading: float) -> None:
        _check_readings(parallel, perpendicular)
        moving = self._moving
        dtheta = self._imu.step(moving.heading, 0.0, heading)
        moving.move(
            (parallel - self._last_parallel) + self._parallel_offset * dtheta,
            (perpendicular - self._last_perpendicular) - self._perpendicular_offset * dtheta,
            dtheta,
        )
        self._last_parallel, self._last_perpendicular = parallel, perpendicular

    def reset_pose(self, pose: Pose2d = _ORIGIN) -> None:
        """Declare the robot to be at ``pose`` now; the current readings become the reference."""
        pose = check_pose("TwoWheelOdometry.reset_pose: pose", pose)
        parallel, perpendicular = self._parallel(), self._perpendicular()
        _check_readings(parallel, perpendicular)
        self._imu.reset(pose.heading)
        self._moving.set(pose)
        self._last_parallel, self._last_perpendicular = parallel, perpendicular

    def __repr__(self) -> str:
        return (
            f"TwoWheelOdometry(parallel_offset={self._parallel_offset!r}, "
            f"perpendicular_offset={self._perpendicular_offset!r}, pose={self.pose!r})"
        )


def _check_readings(parallel: float, perpendicular: float) -> None:
    if not (math.isfinite(parallel) and math.isfinite(perpendicular)):
        finite("TwoWheelOdometry: parallel wheel distance", parallel)
        finite("TwoWheelOdometry: perpendicular wheel distance", perpendicular)
