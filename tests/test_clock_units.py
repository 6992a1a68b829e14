"""Clocks (simulated and monotonic) and the unit helpers."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from robotlib import units
from robotlib.clock import Clock, MonotonicClock, SimClock

# --------------------------------------------------------------------------------- SimClock


def test_sim_clock_only_moves_when_told() -> None:
    clock = SimClock()
    assert clock.now() == 0.0
    assert clock.now() == 0.0
    assert clock.advance(0.01) == pytest.approx(0.01)
    assert clock.now() == pytest.approx(0.01)
    assert clock.advance(0.0) == pytest.approx(0.01)  # a zero step is allowed
    assert SimClock(start=5.0).now() == 5.0


def test_sim_clock_steps_add_up() -> None:
    clock = SimClock()
    for _ in range(1000):
        clock.advance(0.01)
    assert clock.now() == pytest.approx(10.0, abs=1e-9)


@pytest.mark.parametrize("bad", [-0.001, -1.0, math.nan, math.inf, -math.inf])
def test_sim_clock_advance_rejects_bad_steps(bad: float) -> None:
    clock = SimClock(1.0)
    with pytest.raises(ValueError, match="advance"):
        clock.advance(bad)
    assert clock.now() == 1.0  # unchanged by the refused step


def test_sim_clock_set() -> None:
    clock = SimClock(1.0)
    clock.set(2.5)
    assert clock.now() == 2.5
    clock.set(2.5)  # the same time is fine
    assert clock.now() == 2.5
    for bad in (2.4, math.nan, math.inf, -math.inf):
        with pytest.raises(ValueError, match="set"):
            clock.set(bad)
        assert clock.now() == 2.5


@given(st.lists(st.floats(0.0, 1.0), max_size=50))
def test_sim_clock_is_monotonic(steps: list[float]) -> None:
    clock = SimClock()
    previous = clock.now()
    for seconds in steps:
        now = clock.advance(seconds)
        assert now >= previous and now == clock.now()
        previous = now


def test_clocks_satisfy_the_protocol() -> None:
    assert isinstance(SimClock(), Clock)
    assert isinstance(MonotonicClock(), Clock)
    assert repr(SimClock()) == "SimClock(now=0.000000)"


# --------------------------------------------------------------------------- MonotonicClock


def test_monotonic_clock_starts_near_zero_and_never_goes_back() -> None:
    clock = MonotonicClock()
    first = clock.now()
    assert 0.0 <= first < 1.0
    readings = [clock.now() for _ in range(1000)]
    assert all(b >= a for a, b in zip([first, *readings], readings, strict=False))
    assert repr(clock).startswith("MonotonicClock(now=")


# ------------------------------------------------------------------------------------ units


def test_unit_conversions() -> None:
    assert units.inches(1.0) == 0.0254
    assert units.inches(24.0) == pytest.approx(0.6096)
    assert units.feet(1.0) == pytest.approx(0.3048)
    assert units.feet(12.0) == pytest.approx(units.inches(144.0))
    assert units.degrees(180.0) == pytest.approx(math.pi)
    assert units.degrees(-90.0) == pytest.approx(-math.pi / 2)
    assert units.to_degrees(math.pi / 2) == pytest.approx(90.0)
    assert units.to_inches(0.0254) == pytest.approx(1.0)
    assert units.rpm(60.0) == pytest.approx(2 * math.pi)
    assert units.rpm(312.0) == pytest.approx(312.0 * 2 * math.pi / 60)


@given(st.floats(-1e6, 1e6, allow_nan=False))
def test_unit_round_trips(value: float) -> None:
    assert units.to_inches(units.inches(value)) == pytest.approx(value, rel=1e-12, abs=1e-12)
    assert units.to_degrees(units.degrees(value)) == pytest.approx(value, rel=1e-12, abs=1e-12)
