"""Decorator methods of Command, and the timed / waiting commands, on a simulated clock."""

from __future__ import annotations

import functools
import math

import pytest
from command_probes import CANCEL_INCOMING, Part, Probe
from hypothesis import given, settings
from hypothesis import strategies as st

from robotlib.clock import SimClock
from robotlib.command import (
    CommandError,
    CommandScheduler,
    FinallyCommand,
    FunctionalCommand,
    InstantCommand,
    ParallelRaceGroup,
    RunCommand,
    SequentialCommandGroup,
    StartEndCommand,
    WaitCommand,
    WaitUntilCommand,
)
from robotlib.errors import InputError


def step(scheduler: CommandScheduler, clock: SimClock, seconds: float = 0.02) -> None:
    clock.advance(seconds)
    scheduler.run()


# ------------------------------------------------------------------------------ timeouts


def test_with_timeout_interrupts_after_sim_time_passes(scheduler, sim_clock, log):
    cmd = Probe("A", log).with_timeout(2.0)
    cmd.schedule()
    for _ in range(99):
        step(scheduler, sim_clock)
    assert cmd.is_scheduled() and sim_clock.now() < 2.0
    step(scheduler, sim_clock)  # t = 2.0 s (as float sums go)
    assert not cmd.is_scheduled()
    assert log.count("A.exec") == 100
    assert log[-1] == "A.end(True)"
    assert cmd.timed_out()


def test_timeout_seen_from_outside_is_a_normal_finish(scheduler, sim_clock, log):
    # as with commands2's race: the wrapped command is interrupted, the timeout itself finishes
    cmd = Probe("A", log).with_timeout(1.0).finally_do(lambda i: log.append(f"outer({i})"))
    cmd.schedule()
    step(scheduler, sim_clock, 1.0)
    assert log[-2:] == ["A.end(True)", "outer(False)"]


def test_with_timeout_lets_a_command_that_finishes_first_end_normally(scheduler, sim_clock, log):
    cmd = Probe("A", log, finish_after=3).with_timeout(2.0)
    cmd.schedule()
    for _ in range(3):
        step(scheduler, sim_clock)
    assert log[-1] == "A.end(False)"
    assert not cmd.timed_out()


def test_with_timeout_restarts_its_timer_each_time(scheduler, sim_clock, log):
    cmd = Probe("A", log).with_timeout(1.0)
    cmd.schedule()
    step(scheduler, sim_clock, 1.0)
    assert not cmd.is_scheduled()
    sim_clock.advance(10.0)
    cmd.schedule()
    step(scheduler, sim_clock, 0.5)
    assert cmd.is_scheduled()
    step(scheduler, sim_clock, 0.5)
    assert not cmd.is_scheduled()


def test_with_timeout_reads_the_clock_current_at_initialize(scheduler, log):
    first = SimClock()
    scheduler.set_clock(first)
    cmd = Probe("A", log).with_timeout(1.0)  # built while `first` is the clock
    late = SimClock(100.0)
    scheduler.set_clock(late)
    cmd.schedule()
    first.advance(5.0)
    scheduler.run()
    assert cmd.is_scheduled()
    late.advance(1.0)
    scheduler.run()
    assert not cmd.is_scheduled()


def test_explicit_clock_overrides_the_scheduler_clock(scheduler, sim_clock):
    own = SimClock()
    wait = WaitCommand(1.0, clock=own)
    wait.schedule()
    step(scheduler, sim_clock, 5.0)
    assert wait.is_scheduled()
    own.advance(1.0)
    scheduler.run()
    assert not wait.is_scheduled()
    timed = RunCommand(lambda: None).with_timeout(1.0, clock=own)
    timed.schedule()
    step(scheduler, sim_clock, 5.0)
    assert timed.is_scheduled()


def test_wait_command_finishes_after_its_time(scheduler, sim_clock):
    wait = WaitCommand(0.5)
    assert wait.seconds == 0.5 and wait.elapsed() == 0.0
    wait.schedule()
    step(scheduler, sim_clock, 0.3)
    assert wait.is_scheduled() and wait.elapsed() == pytest.approx(0.3)
    step(scheduler, sim_clock, 0.3)
    assert not wait.is_scheduled()


def test_zero_wait_finishes_on_the_first_run(scheduler, sim_clock):
    wait = WaitCommand(0)
    wait.schedule()
    scheduler.run()
    assert not wait.is_scheduled()


@pytest.mark.parametrize("bad", [-1.0, math.nan, "2", None])
def test_bad_durations_are_rejected(bad):
    with pytest.raises(CommandError, match="seconds"):
        WaitCommand(bad)
    with pytest.raises(CommandError, match="seconds"):
        InstantCommand().with_timeout(bad)


def test_infinite_timeout_never_fires(scheduler, sim_clock):
    cmd = RunCommand(lambda: None).with_timeout(math.inf)
    cmd.schedule()
    step(scheduler, sim_clock, 1e9)
    assert cmd.is_scheduled()


@settings(max_examples=40, deadline=None)
@given(
    timeout=st.floats(min_value=0.05, max_value=5.0),
    period=st.sampled_from([0.005, 0.01, 0.02, 0.05]),
)
def test_timeout_ends_on_the_first_loop_at_or_after_the_deadline(timeout, period):
    CommandScheduler.reset_instance()
    scheduler = CommandScheduler.get_instance()
    clock = SimClock()
    scheduler.set_clock(clock)
    ended_at = []
    cmd = (
        RunCommand(lambda: None)
        .finally_do(lambda interrupted: ended_at.append((clock.now(), interrupted)))
        .with_timeout(timeout)
    )
    cmd.schedule()
    while not ended_at:
        clock.advance(period)
        scheduler.run()
    now, interrupted = ended_at[0]
    assert interrupted
    assert timeout - 1e-6 <= now < timeout + period + 1e-6


# ------------------------------------------------------------------------ until / only_while


def test_until_interrupts_when_the_condition_holds(scheduler, log):
    state = {"stop": False}
    cmd = Probe("A", log).until(lambda: state["stop"])
    cmd.schedule()
    scheduler.run()
    state["stop"] = True
    scheduler.run()
    assert log == ["A.init", "A.exec", "A.exec", "A.end(True)"]


def test_until_member_finishing_first_ends_normally(scheduler, log):
    cmd = Probe("A", log, finish_after=1).until(lambda: True)
    cmd.schedule()
    scheduler.run()
    assert log[-1] == "A.end(False)"


def test_only_while_interrupts_when_the_condition_fails(scheduler, log):
    state = {"go": True}
    cmd = Probe("A", log).only_while(lambda: state["go"])
    cmd.schedule()
    scheduler.run()
    assert cmd.is_scheduled()
    state["go"] = False
    scheduler.run()
    assert log[-1] == "A.end(True)"


# ------------------------------------------------------------------------ unless / only_if


def test_unless_skips_the_command_entirely(scheduler, log):
    cmd = Probe("A", log).unless(lambda: True)
    cmd.schedule()
    scheduler.run()
    assert log == [] and not cmd.is_scheduled()


def test_unless_false_runs_the_command(scheduler, log):
    cmd = Probe("A", log, finish_after=1).unless(lambda: False)
    cmd.schedule()
    scheduler.run()
    assert log == ["A.init", "A.exec", "A.end(False)"]


@pytest.mark.parametrize("flag", [True, False])
def test_only_if(scheduler, log, flag):
    cmd = Probe("A", log, finish_after=1).only_if(lambda: flag)
    cmd.schedule()
    scheduler.run()
    assert (log != []) is flag


def test_unless_condition_is_read_at_each_start(scheduler, log):
    state = {"skip": True}
    cmd = Probe("A", log, finish_after=1).unless(lambda: state["skip"])
    cmd.schedule()
    scheduler.run()
    state["skip"] = False
    cmd.schedule()
    scheduler.run()
    assert log == ["A.init", "A.exec", "A.end(False)"]


# --------------------------------------------------------------------- end-time callbacks


def test_finally_do_runs_after_end_with_the_interrupted_flag(scheduler, log):
    cmd = Probe("A", log, finish_after=1).finally_do(lambda i: log.append(f"finally({i})"))
    cmd.schedule()
    scheduler.run()
    other = Probe("B", log).finally_do(lambda i: log.append(f"finally({i})"))
    other.schedule()
    other.cancel()
    assert log == [
        "A.init", "A.exec", "A.end(False)", "finally(False)",
        "B.init", "B.end(True)", "finally(True)",
    ]  # fmt: skip


def test_handle_interrupt_only_on_interruption(scheduler, log):
    normal = Probe("A", log, finish_after=1).handle_interrupt(lambda: log.append("handled"))
    normal.schedule()
    scheduler.run()
    assert "handled" not in log
    cut = Probe("B", log).handle_interrupt(lambda: log.append("handled"))
    cut.schedule()
    cut.cancel()
    assert log[-2:] == ["B.end(True)", "handled"]


def test_finally_do_with_a_callable_taking_no_argument_is_refused_at_construction(log):
    cmd = Probe("Lift", log)
    with pytest.raises(InputError, match="'Lift'.*finally_do.*interrupted.*handle_interrupt"):
        cmd.finally_do(lambda: None)
    with pytest.raises(InputError, match="'Lift'"):
        FinallyCommand(cmd, lambda a, b: None)
    assert not cmd.is_composed()


def test_handle_interrupt_with_a_callable_taking_an_argument_is_refused_at_construction(log):
    cmd = Probe("Lift", log)
    with pytest.raises(InputError, match="'Lift'.*handle_interrupt.*no argument.*finally_do"):
        cmd.handle_interrupt(lambda interrupted: None)
    assert not cmd.is_composed()


def test_end_callbacks_accept_any_callable_that_fits(scheduler, log):
    class Recorder:
        def __init__(self):
            self.calls = []

        def on_end(self, interrupted, *, tag="x"):
            self.calls.append((interrupted, tag))

        def on_cut(self, *args):
            self.calls.append(args)

    rec = Recorder()
    cmd = Probe("A", log).finally_do(rec.on_end).handle_interrupt(rec.on_cut)
    Probe("B", log).finally_do(functools.partial(lambda label, i: None, "label"))
    Probe("C", log).finally_do(print)
    Probe("D", log).finally_do(vars)  # a builtin without a signature: accepted as is
    cmd.schedule()
    cmd.cancel()
    assert rec.calls == [(True, "x"), ()]


# ------------------------------------------------------------------------------ overrides


def test_ignoring_disable_and_with_interrupt_behavior(log):
    cmd = Probe("A", log).ignoring_disable(True)
    assert cmd.runs_when_disabled()
    assert not Probe("B", log, when_disabled=True).ignoring_disable(False).runs_when_disabled()
    cmd = Probe("C", log).with_interrupt_behavior(CANCEL_INCOMING)
    assert cmd.get_interruption_behavior() is CANCEL_INCOMING
    with pytest.raises(CommandError, match="InterruptionBehavior"):
        Probe("D", log).with_interrupt_behavior("cancel_incoming")


def test_wrappers_keep_name_requirements_and_behaviour(log):
    arm = Part("arm")
    for decorate in (
        lambda c: c.with_timeout(1.0),
        lambda c: c.until(lambda: False),
        lambda c: c.only_while(lambda: True),
        lambda c: c.unless(lambda: False),
        lambda c: c.only_if(lambda: True),
        lambda c: c.finally_do(lambda i: None),
        lambda c: c.handle_interrupt(lambda: None),
        lambda c: c.repeatedly(),
        lambda c: c.perpetually(),
    ):
        inner = Probe("A", log, arm, behavior=CANCEL_INCOMING, when_disabled=True)
        outer = decorate(inner)
        assert outer.get_name() == "A"
        assert set(outer.get_requirements()) == {arm}
        assert outer.get_interruption_behavior() is CANCEL_INCOMING
        assert outer.runs_when_disabled()
        assert inner.is_composed()


def test_non_interruptible_command_with_timeout_stays_non_interruptible(scheduler, sim_clock, log):
    arm = Part("arm")
    guarded = Probe("A", log, arm).with_interrupt_behavior(CANCEL_INCOMING).with_timeout(1.0)
    guarded.schedule()
    Probe("B", log, arm).schedule()
    assert guarded.is_scheduled() and "B.init" not in log


def test_with_timeout_interrupted_from_outside(scheduler, sim_clock, log):
    arm = Part("arm")
    cmd = Probe("A", log, arm).with_timeout(5.0)
    cmd.schedule()
    Probe("B", log, arm).schedule()
    assert log == ["A.init", "A.end(True)", "B.init"]


# ----------------------------------------------------------------------- composing ones


def test_and_then_builds_a_sequence_accepting_callables(scheduler, log):
    cmd = Probe("A", log, finish_after=1).and_then(
        lambda: log.append("callable"), Probe("B", log, finish_after=1)
    )
    assert isinstance(cmd, SequentialCommandGroup)
    cmd.schedule()
    scheduler.run()
    assert log == ["A.init", "A.exec", "A.end(False)", "callable"]
    scheduler.run()  # the instant command finishes; B initializes
    assert log[-1] == "B.init"
    scheduler.run()
    assert log[-2:] == ["B.exec", "B.end(False)"]
    assert not cmd.is_scheduled()


def test_before_starting_runs_first(scheduler, log):
    arm = Part("arm")
    cmd = Probe("A", log, finish_after=1).before_starting(lambda: log.append("before"), arm)
    assert set(cmd.get_requirements()) == {arm}
    cmd.schedule()
    assert log == ["before"]
    scheduler.run()
    assert log == ["before", "A.init"]
    scheduler.run()
    assert log == ["before", "A.init", "A.exec", "A.end(False)"]
    cmd2 = Probe("C", log, finish_after=1).before_starting(Probe("B", log, finish_after=1))
    cmd2.schedule()
    scheduler.run()
    scheduler.run()
    assert log[-6:] == ["B.init", "B.exec", "B.end(False)", "C.init", "C.exec", "C.end(False)"]
    assert not cmd2.is_scheduled()


def test_along_with_race_with_deadline_with(scheduler, log):
    together = Probe("A", log, finish_after=1).along_with(Probe("B", log, finish_after=2))
    together.schedule()
    scheduler.run()
    assert together.is_scheduled()
    scheduler.run()
    assert not together.is_scheduled()

    log.clear()
    race = Probe("A2", log, finish_after=1).race_with(Probe("B2", log))
    assert isinstance(race, ParallelRaceGroup)
    race.schedule()
    scheduler.run()
    assert log[-2:] == ["A2.end(False)", "B2.end(True)"]

    log.clear()
    deadline = Probe("D", log, finish_after=1).deadline_with(Probe("E", log))
    deadline.schedule()
    scheduler.run()
    assert log == ["D.init", "E.init", "D.exec", "D.end(False)", "E.exec", "E.end(True)"]


def test_decorators_reject_non_callables(log):
    with pytest.raises(CommandError):
        Probe("A", log).until(True)
    with pytest.raises(CommandError):
        Probe("B", log).only_if(None)
    with pytest.raises(CommandError):
        Probe("C", log).and_then(3)
    with pytest.raises(CommandError):
        Probe("D", log).finally_do("x")


def test_failed_decoration_does_not_compose_the_command(scheduler, log):
    cmd = Probe("A", log)
    with pytest.raises(CommandError):
        cmd.until("not callable")
    assert not cmd.is_composed()
    cmd.schedule()
    assert cmd.is_scheduled()


# ---------------------------------------------------------------------- basic commands


def test_basic_commands(scheduler, log):
    arm = Part("arm")
    InstantCommand(lambda: log.append("instant"), arm).schedule()
    assert log == ["instant"]
    run = RunCommand(lambda: log.append("run"), arm)
    run.schedule()
    scheduler.run()
    scheduler.run()
    assert log == ["instant", "run", "run"]
    run.cancel()

    log.clear()
    start_end = StartEndCommand(lambda: log.append("start"), lambda: log.append("stop"), arm)
    start_end.schedule()
    scheduler.run()
    assert start_end.is_scheduled()
    start_end.cancel()
    assert log == ["start", "stop"]

    log.clear()
    count = {"n": 0}

    def tick():
        count["n"] += 1

    functional = FunctionalCommand(
        lambda: log.append("init"),
        tick,
        lambda interrupted: log.append(f"end({interrupted})"),
        lambda: count["n"] >= 2,
        arm,
    )
    assert set(functional.get_requirements()) == {arm}
    functional.schedule()
    scheduler.run()
    scheduler.run()
    assert log == ["init", "end(False)"] and count["n"] == 2


def test_wait_until_command(scheduler):
    state = {"ready": False}
    wait = WaitUntilCommand(lambda: state["ready"])
    wait.schedule()
    scheduler.run()
    assert wait.is_scheduled()
    state["ready"] = True
    scheduler.run()
    assert not wait.is_scheduled()
    with pytest.raises(CommandError, match="WaitCommand"):
        WaitUntilCommand(2.0)


def test_functional_command_rejects_non_callables():
    with pytest.raises(CommandError, match="on_execute"):
        FunctionalCommand(lambda: None, None, lambda i: None, lambda: True)
    with pytest.raises(CommandError):
        RunCommand(5)
