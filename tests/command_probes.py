"""Test doubles shared by the command tests: a logging ``Probe`` command and a ``Part``."""

from __future__ import annotations

from robotlib.command import Command, InterruptionBehavior, Subsystem

CANCEL_SELF = InterruptionBehavior.CANCEL_SELF
CANCEL_INCOMING = InterruptionBehavior.CANCEL_INCOMING


class Probe(Command):
    """Logs "name.init", "name.exec", "name.end(<interrupted>)"; finishes after N executes."""

    def __init__(
        self,
        name: str,
        log: list[str],
        *requirements: Subsystem,
        finish_after: int | None = None,
        behavior: InterruptionBehavior = CANCEL_SELF,
        when_disabled: bool = False,
    ) -> None:
        self.set_name(name)
        self.log = log
        self.add_requirements(*requirements)
        self.finish_after = finish_after
        self.behavior = behavior
        self.when_disabled = when_disabled
        self.executes = 0

    def initialize(self) -> None:
        self.executes = 0
        self.log.append(f"{self.get_name()}.init")

    def execute(self) -> None:
        self.executes += 1
        self.log.append(f"{self.get_name()}.exec")

    def is_finished(self) -> bool:
        return self.finish_after is not None and self.executes >= self.finish_after

    def end(self, interrupted: bool) -> None:
        self.log.append(f"{self.get_name()}.end({interrupted})")

    def get_interruption_behavior(self) -> InterruptionBehavior:
        return self.behavior

    def runs_when_disabled(self) -> bool:
        return self.when_disabled


class Part(Subsystem):
    def __init__(self, name: str, log: list[str] | None = None) -> None:
        self.set_name(name)
        self.log = log

    def periodic(self) -> None:
        if self.log is not None:
            self.log.append(f"{self.get_name()}.periodic")

    def simulation_periodic(self) -> None:
        if self.log is not None:
            self.log.append(f"{self.get_name()}.sim")
