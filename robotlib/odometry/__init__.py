"""Odometry: the robot's field pose from dead wheels or drive encoders (and optionally an IMU).

Frame: field frame, +x forward, +y left, heading counter-clockwise positive, wrapped to
(-pi, pi]; metres and radians. Wheel readings are rolled distances (m).
"""

from robotlib.odometry.differential_odometry import DifferentialOdometry
from robotlib.odometry.factory import create_odometry
from robotlib.odometry.holonomic_odometry import HolonomicOdometry
from robotlib.odometry.odometry_subsystem import Odometry, OdometrySubsystem

__all__ = [
    "DifferentialOdometry",
    "HolonomicOdometry",
    "Odometry",
    "OdometrySubsystem",
    "create_odometry",
]
