"""``create_drivebase``: the drive subsystem a robot config describes."""

from __future__ import annotations

from typing import TYPE_CHECKING

from robotlib.drivebase.differential_drive import DifferentialDrive
from robotlib.drivebase.mecanum_drive import MecanumDrive
from robotlib.errors import ConfigError

if TYPE_CHECKING:
    from robotlib.config.robot import RobotConfig
    from robotlib.hardware.hardware_map import HardwareMap

_DRIVEBASES: dict[str, type[MecanumDrive] | type[DifferentialDrive]] = {
    "mecanum": MecanumDrive,
    "differential": DifferentialDrive,
}


def create_drivebase(
    robot_config: RobotConfig, hardware_map: HardwareMap
) -> MecanumDrive | DifferentialDrive:
    """A ``MecanumDrive`` or ``DifferentialDrive`` for ``robot_config.drivebase``, with its
    motors looked up in ``hardware_map`` (a missing or mistyped motor is a ``ConfigError``)."""
    config = robot_config.drivebase
    kind = getattr(config, "type", None)
    drive_class = _DRIVEBASES.get(kind) if isinstance(kind, str) else None
    if drive_class is None:
        known = ", ".join(_DRIVEBASES)
        raise ConfigError(f"drivebase.type: unknown drivebase {kind!r}; expected one of: {known}")
    return drive_class.from_config(config, hardware_map)
