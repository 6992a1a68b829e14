"""``CommandOpMode``: an opmode that runs the command scheduler, as in FTCLib.

Override ``initialize()`` to build subsystems, bind triggers and schedule commands. After start,
the scheduler runs once per loop, before the optional ``loop()`` hook. At stop every running
command is ended with ``end(interrupted=True)`` and the scheduler is reset, so nothing leaks
into the next opmode.

Commands passed to ``schedule()`` during init start at start, not at once, so a timed command
(``with_timeout``, ``WaitCommand``) does not run down its time while the robot waits in init.
(``command.schedule()`` called directly bypasses this and starts the command immediately.)
"""

from __future__ import annotations

from robotlib.command import Command, CommandScheduler, Subsystem
from robotlib.opmode.opmode import OpMode


class CommandOpMode(OpMode):
    """Build the robot in ``initialize()``; the scheduler does the rest."""

    def __init__(self) -> None:
        super().__init__()
        self._scheduled_at_start: list[Command] = []
        self._started = False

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
        """Schedule commands on the scheduler; during init they are held until start."""
        if self._started:
            self.scheduler.schedule(*commands)
        else:
            self._scheduled_at_start.extend(commands)

    def run(self) -> None:
        """Run the scheduler once: subsystems' periodic, triggers, commands."""
        CommandScheduler.get_instance().run()

    def reset(self) -> None:
        """End every running command (interrupted) and forget all scheduler state."""
        try:
            self.scheduler.shutdown()
        finally:
            CommandScheduler.reset_instance()

    def init(self) -> None:
        self.initialize()

    def run_init(self) -> None:
        self.scheduler.set_clock(self.clock)
        super().run_init()

    def run_start(self) -> None:
        self._started = True
        held, self._scheduled_at_start = self._scheduled_at_start, []
        self.scheduler.schedule(*held)
        super().run_start()

    def run_loop(self) -> None:
        """One loop of the run phase (runner): the scheduler, then ``OpMode.run_loop``'s
        ``loop()`` and telemetry (written out: ``super()`` costs as much again every loop)."""
        self.run()
        self.loop()
        telemetry = self.telemetry  # _send_telemetry() inline: nothing to send most loops
        if telemetry._items or telemetry._lines:
            telemetry.update()

    def run_stop(self) -> None:
        try:
            super().run_stop()
        finally:
            self.reset()
