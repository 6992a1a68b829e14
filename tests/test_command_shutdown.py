"""Ending commands when something raises, and ``CommandScheduler.shutdown()`` at opmode stop."""

from __future__ import annotations

import pytest
from command_probes import CANCEL_INCOMING, Part, Probe

from robotlib.command import (
    CommandError,
    InstantCommand,
    ParallelCommandGroup,
    RunCommand,
    SequentialCommandGroup,
    Trigger,
)


class EndRaises(Probe):
    """A probe whose ``end()`` logs, then raises."""

    def end(self, interrupted: bool) -> None:
        super().end(interrupted)
        raise RuntimeError(f"{self.get_name()}.end failed")


def ends(log: list[str]) -> list[str]:
    return [entry for entry in log if ".end(" in entry]


# ------------------------------------------------------------- every command is ended


def test_cancel_all_ends_every_command_when_an_end_raises(scheduler, log):
    arm = Part("arm")
    commands = [Probe("A", log, arm), EndRaises("B", log), Probe("C", log), EndRaises("D", log)]
    scheduler.schedule(*commands)
    with pytest.raises(RuntimeError, match="B.end failed") as caught:
        scheduler.cancel_all()
    assert ends(log) == ["A.end(True)", "B.end(True)", "C.end(True)", "D.end(True)"]
    assert scheduler.get_scheduled_commands() == ()
    assert scheduler.requiring(arm) is None
    assert any("D.end failed" in note for note in caught.value.__notes__)


def test_cancel_of_several_commands_ends_each_when_an_end_raises(scheduler, log):
    first, second = EndRaises("A", log), Probe("B", log)
    scheduler.schedule(first, second)
    with pytest.raises(RuntimeError, match="A.end failed"):
        scheduler.cancel(first, second)
    assert ends(log) == ["A.end(True)", "B.end(True)"]
    assert scheduler.get_scheduled_commands() == ()


def test_disable_ends_every_command_when_an_end_raises(scheduler, log):
    scheduler.schedule(EndRaises("A", log), Probe("B", log), Probe("K", log, when_disabled=True))
    with pytest.raises(RuntimeError, match="A.end failed"):
        scheduler.disable()
    assert ends(log) == ["A.end(True)", "B.end(True)"]
    assert [c.get_name() for c in scheduler.get_scheduled_commands()] == ["K"]


def test_cancel_all_still_carries_out_requests_made_by_ends_that_succeed(scheduler, log):
    follow = Probe("F", log)
    Probe("A", log).finally_do(lambda interrupted: follow.schedule()).schedule()
    scheduler.cancel_all()
    assert follow.is_scheduled()  # cancel_all() is no shutdown: see shutdown() below


# ------------------------------------------------- queued requests do not survive a crash


def test_schedule_queued_before_a_crash_in_execute_is_dropped(scheduler, log):
    victim = Probe("B", log)

    class Spawner(Probe):
        def execute(self) -> None:
            super().execute()
            victim.schedule()

    def boom() -> None:
        raise RuntimeError("boom")

    scheduler.schedule(Spawner("S", log), RunCommand(boom))
    with pytest.raises(RuntimeError, match="boom"):
        scheduler.run()
    assert not victim.is_scheduled()
    scheduler.cancel_all()  # the stop of the opmode
    assert "B.init" not in log
    assert scheduler.get_scheduled_commands() == ()


def test_schedule_queued_by_an_end_that_raises_is_dropped(scheduler, log):
    victim = Probe("B", log)

    class Spawner(EndRaises):
        def end(self, interrupted: bool) -> None:
            victim.schedule()
            super().end(interrupted)

    spawner = Spawner("S", log)
    spawner.schedule()
    with pytest.raises(RuntimeError):
        spawner.cancel()
    Probe("C", log).schedule()  # the next operation used to replay the stale request
    assert not victim.is_scheduled()
    assert "B.init" not in log


def test_requests_queued_behind_one_that_raises_are_dropped(scheduler, log):
    late = Probe("L", log)

    class InitRaises(Probe):
        def initialize(self) -> None:
            super().initialize()
            raise RuntimeError("init failed")

    bad = InitRaises("X", log)

    class Spawner(Probe):
        def execute(self) -> None:
            super().execute()
            bad.schedule()
            late.schedule()

    Spawner("S", log).schedule()
    with pytest.raises(RuntimeError, match="init failed"):
        scheduler.run()
    assert not late.is_scheduled()
    InstantCommand().schedule()
    assert "L.init" not in log


def test_scheduler_works_normally_after_a_dropped_queue(scheduler, log):
    def boom() -> None:
        raise RuntimeError("boom")

    bad = RunCommand(boom)
    bad.schedule()
    with pytest.raises(RuntimeError):
        scheduler.run()
    bad.cancel()
    follow = Probe("F", log)
    spawner = Probe("S", log, finish_after=1).finally_do(lambda i: follow.schedule())
    spawner.schedule()
    scheduler.run()
    assert follow.is_scheduled()


# ---------------------------------------------------------------------------- shutdown


def test_shutdown_ends_every_command_interrupted(scheduler, log):
    arm, claw = Part("arm"), Part("claw")
    group = SequentialCommandGroup(Probe("A", log, arm, finish_after=1), Probe("B", log, arm))
    stubborn = Probe("C", log, claw, behavior=CANCEL_INCOMING, when_disabled=True)
    scheduler.schedule(group, stubborn)
    scheduler.run()
    scheduler.run()
    scheduler.shutdown()
    assert ends(log) == ["A.end(False)", "B.end(True)", "C.end(True)"]
    assert scheduler.get_scheduled_commands() == ()
    assert scheduler.requiring(arm) is None and scheduler.requiring(claw) is None


def test_shutdown_ignores_schedules_made_from_end(scheduler, log):
    other = Probe("O", log)
    Probe("A", log).finally_do(lambda interrupted: other.schedule()).schedule()
    scheduler.shutdown()
    assert not other.is_scheduled()
    assert "O.init" not in log
    assert scheduler.get_scheduled_commands() == ()


def test_shutdown_ignores_schedules_made_from_end_of_a_group_member(scheduler, log):
    other = Probe("O", log)
    member = Probe("A", log).finally_do(lambda interrupted: other.schedule())
    ParallelCommandGroup(member, Probe("B", log)).schedule()
    scheduler.shutdown()
    assert scheduler.get_scheduled_commands() == ()
    assert "O.init" not in log


def test_shutdown_ends_every_command_when_an_end_raises(scheduler, log):
    other = Probe("O", log)

    class Spawner(EndRaises):
        def end(self, interrupted: bool) -> None:
            other.schedule()
            super().end(interrupted)

    scheduler.schedule(Probe("A", log), Spawner("S", log), Probe("C", log))
    with pytest.raises(RuntimeError, match="S.end failed"):
        scheduler.shutdown()
    assert ends(log) == ["A.end(True)", "S.end(True)", "C.end(True)"]
    assert scheduler.get_scheduled_commands() == ()
    Probe("D", log).schedule()
    assert "O.init" not in log and "D.init" not in log


def test_after_shutdown_nothing_is_scheduled(scheduler, log):
    arm = Part("arm")
    arm.set_default_command(Probe("default", log, arm))
    state = {"pressed": False}
    Trigger(lambda: state["pressed"]).on_true(Probe("T", log))
    scheduler.shutdown()
    Probe("A", log).schedule()
    state["pressed"] = True
    scheduler.run()
    assert scheduler.get_scheduled_commands() == ()
    assert log == []


def test_shutdown_twice_is_harmless(scheduler, log):
    Probe("A", log).schedule()
    scheduler.shutdown()
    scheduler.shutdown()
    assert log == ["A.init", "A.end(True)"]


def test_shutdown_from_inside_a_command_is_refused(scheduler, log):
    errors = []

    def stop() -> None:
        try:
            scheduler.shutdown()
        except CommandError as exc:
            errors.append(exc)

    RunCommand(stop).schedule()
    scheduler.run()
    assert len(errors) == 1 and "shutdown" in str(errors[0])
