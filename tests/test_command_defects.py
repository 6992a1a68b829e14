"""FTCLib scheduler defects that robotlib must not reproduce (one section per defect)."""

from __future__ import annotations

import pytest
from command_probes import Part

from robotlib.command import (
    Command,
    CommandScheduler,
    IllegalCommandUse,
    InstantCommand,
    RunCommand,
    SequentialCommandGroup,
    Subsystem,
    WaitCommand,
)


class Logged(Command):
    def __init__(self, name: str, log: list[str], *requirements: Subsystem) -> None:
        self.set_name(name)
        self.log = log
        self.add_requirements(*requirements)

    def initialize(self) -> None:
        self.log.append(f"{self.get_name()}.init")

    def end(self, interrupted: bool) -> None:
        self.log.append(f"{self.get_name()}.end({interrupted})")


# 1. initialize() ran before the command was registered as scheduled ---------------------------


def test_command_is_scheduled_during_its_own_initialize(scheduler):
    seen = []

    class Checks(Command):
        def initialize(self):
            seen.append((self.is_scheduled(), scheduler.is_scheduled(self)))

    Checks().schedule()
    assert seen == [(True, True)]


def test_initialize_may_schedule_an_independent_command(scheduler, log):
    other = Logged("other", log)

    class Starter(Logged):
        def initialize(self):
            super().initialize()
            other.schedule()

    starter = Starter("starter", log)
    starter.schedule()
    assert log == ["starter.init", "other.init"]
    assert scheduler.is_scheduled(starter, other)


def test_initialize_scheduling_a_rival_hands_the_subsystem_over_cleanly(scheduler, log):
    arm = Part("arm")
    rival = Logged("rival", log, arm)

    class Starter(Logged):
        def initialize(self):
            super().initialize()
            rival.schedule()

    starter = Starter("starter", log, arm)
    starter.schedule()
    assert log == ["starter.init", "starter.end(True)", "rival.init"]
    assert scheduler.requiring(arm) is rival and not starter.is_scheduled()
    scheduler.run()
    assert scheduler.get_scheduled_commands() == (rival,)


def test_initialize_cancelling_itself_ends_it_once(scheduler, log):
    class Quitter(Logged):
        def initialize(self):
            super().initialize()
            self.cancel()

    quitter = Quitter("q", log)
    quitter.schedule()
    assert log == ["q.init", "q.end(True)"]
    assert not quitter.is_scheduled()


# 2. cancel_all() failed with two or more commands ---------------------------------------------


def test_cancel_all_with_many_commands(scheduler, log):
    commands = [Logged(f"c{i}", log, Part(f"p{i}")) for i in range(5)]
    scheduler.schedule(*commands)
    scheduler.cancel_all()
    assert scheduler.get_scheduled_commands() == ()
    assert [e for e in log if "end" in e] == [f"c{i}.end(True)" for i in range(5)]
    for i in range(5):
        assert scheduler.requiring(next(iter(commands[i].get_requirements()))) is None


def test_cancel_all_when_ends_schedule_more_commands(scheduler, log):
    spawned = [Logged(f"s{i}", log) for i in range(3)]

    class Spawner(Logged):
        def __init__(self, i):
            super().__init__(f"c{i}", log)
            self.i = i

        def end(self, interrupted):
            super().end(interrupted)
            spawned[self.i].schedule()

    scheduler.schedule(*(Spawner(i) for i in range(3)))
    scheduler.cancel_all()
    assert scheduler.get_scheduled_commands() == tuple(spawned)


# 3. end() that cancels itself or schedules a rival recursed / double-ended ---------------------


def test_end_cancelling_itself_ends_once(scheduler, log):
    class SelfCancel(Logged):
        def end(self, interrupted):
            super().end(interrupted)
            self.cancel()

    cmd = SelfCancel("A", log)
    cmd.schedule()
    cmd.cancel()
    assert log == ["A.init", "A.end(True)"]
    finishing = SelfCancel("B", log)
    finishing.is_finished = lambda: True
    finishing.schedule()
    scheduler.run()
    assert log[-2:] == ["B.init", "B.end(False)"]


def test_end_scheduling_a_rival_for_the_same_subsystem(scheduler, log):
    arm = Part("arm")
    rival = Logged("rival", log, arm)

    class HandsOver(Logged):
        def end(self, interrupted):
            super().end(interrupted)
            rival.schedule()

    first = HandsOver("first", log, arm)
    first.schedule()
    first.cancel()
    assert log == ["first.init", "first.end(True)", "rival.init"]
    assert scheduler.requiring(arm) is rival


def test_ping_pong_rivals_do_not_recurse(scheduler, log):
    arm = Part("arm")

    class PingPong(Logged):
        partner: Command

        def end(self, interrupted):
            super().end(interrupted)
            self.partner.schedule()

    ping, pong = PingPong("ping", log, arm), PingPong("pong", log, arm)
    ping.partner, pong.partner = pong, ping
    ping.schedule()
    pong.schedule()  # interrupts ping, whose end() schedules ping's partner (pong, already in)
    assert log == ["ping.init", "ping.end(True)", "pong.init"]
    assert scheduler.requiring(arm) is pong
    pong.cancel()  # pong's end() schedules ping back
    assert log[-2:] == ["pong.end(True)", "ping.init"]
    assert scheduler.requiring(arm) is ping


def test_end_rescheduling_itself_restarts_it(scheduler, log):
    class Again(Logged):
        def end(self, interrupted):
            super().end(interrupted)
            if not interrupted:
                self.schedule()

        def is_finished(self):
            return True

    cmd = Again("A", log)
    cmd.schedule()
    scheduler.run()
    scheduler.run()
    assert log == ["A.init", "A.end(False)", "A.init", "A.end(False)", "A.init"]


# 4. the group registry outlived reset_instance() -----------------------------------------------


def test_command_composed_in_one_opmode_is_usable_after_reset(log):
    member = Logged("member", log)
    SequentialCommandGroup(member)
    assert member.is_composed()
    with pytest.raises(IllegalCommandUse):
        member.schedule()
    CommandScheduler.reset_instance()
    assert not member.is_composed()
    member.schedule()
    assert member.is_scheduled()
    member.cancel()
    SequentialCommandGroup(member)  # and may join a new group
    assert member.is_composed()


def test_decorated_command_is_reusable_after_reset(scheduler):
    inner = InstantCommand()
    inner.with_timeout(1.0)
    CommandScheduler.reset_instance()
    inner.with_timeout(1.0).schedule()


# 5. re-registering a subsystem erased its default command --------------------------------------


def test_re_registering_keeps_the_default_command(scheduler, log):
    arm = Part("arm")
    default = Logged("default", log, arm)
    arm.set_default_command(default)
    scheduler.register_subsystem(arm)
    arm.register()
    assert arm.get_default_command() is default
    assert scheduler.get_subsystems() == (arm,)
    scheduler.run()
    assert log == ["default.init"]


# 6. a default command built with a decorator was rejected -------------------------------------


def test_decorated_default_command_is_accepted(scheduler, sim_clock):
    arm = Part("arm")
    runs = []
    default = RunCommand(lambda: runs.append(sim_clock.now()), arm).with_timeout(2.0)
    arm.set_default_command(default)
    assert arm.get_default_command() is default
    scheduler.run()
    assert default.is_scheduled()
    for _ in range(10):
        sim_clock.advance(0.5)
        scheduler.run()
    # the timed-out default command is rescheduled right away: it keeps running in 2 s slices
    assert default.is_scheduled() and len(runs) == 10


@pytest.mark.parametrize(
    "decorate",
    [
        lambda c, arm: c.until(lambda: False),
        lambda c, arm: c.finally_do(lambda i: None),
        lambda c, arm: c.repeatedly(),
        lambda c, arm: c.with_name("named"),
        lambda c, arm: c.along_with(WaitCommand(1.0)),
        lambda c, arm: c.before_starting(lambda: None),
        lambda c, arm: InstantCommand().and_then(c),
        lambda c, arm: c.ignoring_disable(True),
    ],
)
def test_any_decorated_command_requiring_the_subsystem_can_be_default(decorate):
    arm = Part("arm")
    cmd = decorate(RunCommand(lambda: None, arm), arm)
    arm.set_default_command(cmd)
    assert arm.get_default_command() is cmd


def test_a_composed_command_cannot_be_a_default_command():
    arm = Part("arm")
    inner = RunCommand(lambda: None, arm)
    inner.with_timeout(1.0)
    with pytest.raises(IllegalCommandUse, match="composition"):
        arm.set_default_command(inner)
