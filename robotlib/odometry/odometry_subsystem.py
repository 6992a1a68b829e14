"""``OdometrySubsystem``: keeps an odometry's pose current, once per scheduler loop."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Protocol, runtime_checkable

from robotlib.command import Subsystem
from robotlib.errors import InputError
from robotlib.geometry import Pose2d
from robotlib.odometry._base import loop_access

_ORIGIN = Pose2d()


@runtime_checkable
class Odometry(Protocol):
    """What ``OdometrySubsystem`` needs: ``HolonomicOdometry`` and ``DifferentialOdometry``
    both qualify, as does any pose estimator with these three members."""

    @property
    def pose(self) -> Pose2d: ...

    def update(self) -> Pose2d: ...

    def reset_pose(self, pose: Pose2d = _ORIGIN) -> None: ...


class OdometrySubsystem(Subsystem):
    """Runs ``odometry.update()`` in ``periodic()``, i.e. at the start of every scheduler run
    before any command executes, so commands always see this loop's pose.

    ``pose`` is the field pose (m, rad; +x forward, +y left, CCW). ``log_values()`` reports it
    as ``est_x``, ``est_y`` (m) and ``est_heading`` (rad, (-pi, pi]).
    """

    def __init__(self, odometry: Odometry) -> None:
        super().__init__()
        if not isinstance(odometry, Odometry):
            raise InputError(
                f"OdometrySubsystem needs an odometry with pose, update() and reset_pose(), "
                f"got {odometry!r}"
            )
        self._odometry = odometry
        # robotlib's odometries update and log from their float pose, building no Pose2d a loop
        self._advance, self._moving = loop_access(odometry)

    @property
    def odometry(self) -> Odometry:
        """The odometry this subsystem updates."""
        return self._odometry

    @property
    def pose(self) -> Pose2d:
        """The estimated field pose as of the last ``periodic()`` (or reset)."""
        return self._odometry.pose

    def reset_pose(self, pose: Pose2d = _ORIGIN) -> None:
        """Declare the robot to be at ``pose`` now (without a jump from old wheel readings)."""
        self._odometry.reset_pose(pose)

    def update(self) -> Pose2d:
        """Update the odometry now and return the pose (``periodic()`` does this each loop)."""
        return self._odometry.update()

    def periodic(self) -> None:
        """Update the pose from the wheels; called by the scheduler every loop."""
        self._advance()

    def log_values(self) -> Mapping[str, float]:
        """The estimated pose: ``est_x``, ``est_y`` (m), ``est_heading`` (rad)."""
        moving = self._moving
        if moving is None:
            x, y, heading = self._odometry.pose._components()
            return {"est_x": x, "est_y": y, "est_heading": heading}
        return {"est_x": moving.x, "est_y": moving.y, "est_heading": moving.heading}

    def log_units(self) -> Mapping[str, str]:
        return {"est_x": "m", "est_y": "m", "est_heading": "rad"}
