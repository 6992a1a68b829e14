"""The current scheduler, for modules that the scheduler module itself imports (internal).

``command.py`` and ``subsystem.py`` cannot import ``scheduler.py`` at module level (it imports
them), and an import statement inside every ``is_scheduled()`` call costs more than the call.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from robotlib.command.scheduler import CommandScheduler

_scheduler_class: type[CommandScheduler] | None = None


def current_scheduler() -> CommandScheduler:
    """``CommandScheduler.get_instance()``."""
    global _scheduler_class
    cls = _scheduler_class
    if cls is None:
        from robotlib.command.scheduler import CommandScheduler

        cls = _scheduler_class = CommandScheduler
    return cls.get_instance()
