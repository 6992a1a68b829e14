"""Shared pytest fixtures."""

from __future__ import annotations

import pytest

from robotlib.clock import SimClock
from robotlib.command import CommandScheduler


@pytest.fixture(autouse=True)
def _fresh_command_scheduler():
    """Every test starts and ends with a new, empty ``CommandScheduler`` instance."""
    CommandScheduler.reset_instance()
    yield
    CommandScheduler.reset_instance()


@pytest.fixture
def scheduler() -> CommandScheduler:
    return CommandScheduler.get_instance()


@pytest.fixture
def log() -> list[str]:
    return []


@pytest.fixture
def sim_clock() -> SimClock:
    """A ``SimClock`` at t = 0 s, installed as the scheduler's clock."""
    clock = SimClock()
    CommandScheduler.get_instance().set_clock(clock)
    return clock
