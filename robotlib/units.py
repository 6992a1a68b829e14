"""Helpers for people who think in inches and degrees. Every robotlib API takes SI units."""

from __future__ import annotations

import math

METRES_PER_INCH = 0.0254


def inches(value: float) -> float:
    """Convert inches to metres."""
    return value * METRES_PER_INCH


def feet(value: float) -> float:
    """Convert feet to metres."""
    return value * 12.0 * METRES_PER_INCH


def degrees(value: float) -> float:
    """Convert degrees to radians."""
    return math.radians(value)


def to_inches(metres: float) -> float:
    """Convert metres to inches."""
    return metres / METRES_PER_INCH


def to_degrees(radians: float) -> float:
    """Convert radians to degrees."""
    return math.degrees(radians)


def rpm(value: float) -> float:
    """Convert revolutions per minute to rad/s."""
    return value * 2.0 * math.pi / 60.0
