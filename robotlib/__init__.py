"""robotlib: a command-based robot framework with a simulator and a CAN motor backend.

One frame everywhere (WPILib / REP-103): +x forward, +y left, heading counter-clockwise positive,
angles wrapped to (-pi, pi]. SI units everywhere: metres, radians, seconds.
"""

__version__ = "0.1.0"
