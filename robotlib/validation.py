"""Argument checks shared across robotlib: a bad number raises ``ValueError`` naming it."""

from __future__ import annotations

import math

from robotlib.errors import InputError


def finite(name: str, value: float) -> float:
    """``value`` as a float; NaN or infinity raises ``ValueError`` naming ``name``."""
    value = float(value)
    if not math.isfinite(value):
        raise InputError(f"{name} must be finite, got {value!r}")
    return value


def positive(name: str, value: float) -> float:
    """``value`` as a float that is finite and > 0, else ``ValueError`` naming ``name``."""
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise InputError(f"{name} must be finite and > 0, got {value!r}")
    return value


def unit_input(name: str, value: float) -> float:
    """A normalised input such as a stick or a power: finite (else ``ValueError``), clamped to
    [-1, 1]."""
    value = finite(name, value)
    return -1.0 if value < -1.0 else 1.0 if value > 1.0 else value
