"""Commands that keep another command going: ``RepeatCommand`` and ``PerpetualCommand``."""

from __future__ import annotations

from robotlib.command.command import Command
from robotlib.command.wrapper import WrapperCommand


class RepeatCommand(WrapperCommand):
    """Runs ``command`` again each time it finishes; never finishes by itself.

    When the inner command finishes it gets ``end(False)``; it is re-initialized at the start of
    the next loop (never twice in one loop). Interrupting the repeat interrupts the inner command
    if it is running.
    """

    def __init__(self, command: Command) -> None:
        super().__init__(command)
        self._ended = False

    def initialize(self) -> None:
        """Initialize the inner command."""
        self._ended = False
        self._command.initialize()

    def execute(self) -> None:
        """Restart the inner command if it ended last loop, execute it, end it if finished."""
        command = self._command
        if self._ended:
            self._ended = False
            command.initialize()
        command.execute()
        if command.is_finished():
            command.end(False)
            self._ended = True

    def is_finished(self) -> bool:
        """Never: a repeat runs until it is interrupted."""
        return False

    def end(self, interrupted: bool) -> None:
        """End the inner command unless it already ended this loop."""
        if not self._ended:
            self._command.end(interrupted)
        self._ended = True


class PerpetualCommand(WrapperCommand):
    """Runs ``command`` with its ``is_finished()`` ignored, so it runs until interrupted.

    Prefer ``repeatedly()`` for a command that should restart; this one keeps executing the same
    run of the inner command.
    """

    def is_finished(self) -> bool:
        """Never."""
        return False
