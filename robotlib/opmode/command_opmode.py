"""``CommandOpMode``: an opmode that runs the command scheduler, as in FTCLib.

Override ``initialize()`` to build subsystems, bind triggers and schedule commands. After start,
the scheduler runs once per loop. At stop every running command is ended with
``end(interrupted=True)`` and the scheduler is reset, so nothing leaks into the next opmode.
"""

from __future__ import annotations

from robotlib.command import Command, CommandScheduler, Subsystem
from robotlib.opmode.opmode import OpMode


class CommandOpMode(OpMode):
    """Build the robot in ``initialize()``; the scheduler does the rest."""

    def initialize(self) -> None:
        """Create subsystems and schedule commands; called once at init."""

    @property
    def scheduler(self) -> CommandScheduler:
        return CommandScheduler.get_instance()

    def register(self, *subsystems: Subsystem) -> None:
        """Register subsystems whose ``periodic()`` should run (they usually register
        themselves when constructed)."""
        self.scheduler.register_subsystem(*subsystems)

    def schedule(self, *commands: Command) -> None:
        """Schedule commands on the scheduler."""
        self.scheduler.schedule(*commands)

    def run(self) -> None:
        """Run the scheduler once: subsystems' periodic, triggers, commands."""
        self.scheduler.run()

    def reset(self) -> None:
        """End every running command (interrupted) and forget all scheduler state."""
        self.scheduler.cancel_all()
        CommandScheduler.reset_instance()

    def run_init(self) -> None:
        CommandScheduler.reset_instance()
        self.scheduler.set_clock(self.clock)
        super().run_init()

    def init(self) -> None:
        self.initialize()

    def loop(self) -> None:
        self.run()

    def run_stop(self) -> None:
        try:
            super().run_stop()
        finally:
            self.reset()
