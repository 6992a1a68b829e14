"""``OdometryBase``: the pose that robotlib's odometries share, kept as floats.

Each loop an odometry moves its pose by the wheels' motion. It keeps it in a
``geometry._MovingPose`` (plain floats, moved in place) and builds the ``Pose2d`` only when
``pose`` (or ``update()``'s result) is read: a ``Pose2d`` is three objects, and the loop itself
(``OdometrySubsystem.periodic`` and ``log_values``) reads the floats instead.
"""

from __future__ import annotations

from collections.abc import Callable

from robotlib.geometry import Pose2d, _MovingPose


class OdometryBase:
    """What ``HolonomicOdometry``, ``TwoWheelOdometry`` and ``DifferentialOdometry`` share: the
    pose as floats (``_moving``) and ``update()`` as ``_advance()`` plus the ``Pose2d``."""

    __slots__ = ("_moving",)
    _moving: _MovingPose

    @property
    def pose(self) -> Pose2d:
        """The estimated field pose after the last update."""
        return self._moving.pose()

    def update(self) -> Pose2d:
        """Read the wheels (and heading), move the pose by the motion since the last update."""
        self._advance()
        return self._moving.pose()

    def _advance(self) -> None:
        """``update()`` without building the ``Pose2d``."""
        raise NotImplementedError


def loop_access(odometry: object) -> tuple[Callable[[], object], _MovingPose | None]:
    """How a loop updates ``odometry`` and reads its pose: one of robotlib's odometries through
    ``_advance()`` and its float pose; any other, or a subclass that changes ``update`` or
    ``pose``, through ``update()`` (looked up at each call) and ``pose`` (None for the float
    pose)."""
    kind = type(odometry)
    if (
        isinstance(odometry, OdometryBase)
        and kind.update is OdometryBase.update
        and kind.pose is OdometryBase.pose
    ):
        return odometry._advance, odometry._moving
    return lambda: odometry.update(), None  # type: ignore[attr-defined]  # checked by the caller
