"""Groups and the other compositions: lifecycle of members, flags, requirements."""

from __future__ import annotations

import pytest
from command_probes import CANCEL_INCOMING, CANCEL_SELF, Part, Probe

from robotlib.command import (
    CommandError,
    ConditionalCommand,
    DeferredCommand,
    InstantCommand,
    ParallelCommandGroup,
    ParallelDeadlineGroup,
    ParallelRaceGroup,
    PerpetualCommand,
    ProxyCommand,
    RepeatCommand,
    ScheduleCommand,
    SelectCommand,
    SequentialCommandGroup,
    WaitCommand,
)

# ----------------------------------------------------------------------------- sequential


def test_sequential_initializes_the_next_member_in_the_loop_and_executes_it_in_the_next(
    scheduler, log
):
    # commands2 2024: the finished member ends and the next one initializes in the same loop;
    # the next one first executes in the following loop
    group = SequentialCommandGroup(Probe("A", log, finish_after=1), Probe("B", log, finish_after=2))
    group.schedule()
    assert log == ["A.init"]
    scheduler.run()
    assert log == ["A.init", "A.exec", "A.end(False)", "B.init"]
    scheduler.run()
    assert log[-1] == "B.exec" and group.is_scheduled()
    scheduler.run()
    assert log[-2:] == ["B.exec", "B.end(False)"]
    assert not group.is_scheduled()


def test_sequential_of_instant_commands_takes_one_loop_per_member(scheduler):
    calls = []
    group = SequentialCommandGroup(*(InstantCommand(lambda i=i: calls.append(i)) for i in range(5)))
    group.schedule()
    assert calls == [0]  # the first member initializes when the group is scheduled
    for loop in range(1, 5):
        scheduler.run()
        assert calls == list(range(loop + 1)) and group.is_scheduled()
    scheduler.run()
    assert not group.is_scheduled()


def test_sequential_interrupted_ends_only_the_current_member(scheduler, log):
    group = SequentialCommandGroup(
        Probe("A", log, finish_after=1), Probe("B", log), Probe("C", log)
    )
    group.schedule()
    scheduler.run()
    scheduler.run()
    group.cancel()
    assert log == ["A.init", "A.exec", "A.end(False)", "B.init", "B.exec", "B.end(True)"]


def test_sequential_interrupted_right_after_hand_over_ends_the_new_member(scheduler, log):
    group = SequentialCommandGroup(Probe("A", log, finish_after=1), Probe("B", log))
    group.schedule()
    scheduler.run()
    group.cancel()
    assert log == ["A.init", "A.exec", "A.end(False)", "B.init", "B.end(True)"]


def test_sequential_can_be_run_again(scheduler, log):
    group = SequentialCommandGroup(Probe("A", log, finish_after=1))
    for _ in range(2):
        group.schedule()
        scheduler.run()
    assert log == ["A.init", "A.exec", "A.end(False)"] * 2


def test_empty_groups_finish_in_their_first_run(scheduler):
    for group in (SequentialCommandGroup(), ParallelCommandGroup(), ParallelRaceGroup()):
        group.schedule()
        scheduler.run()
        assert not group.is_scheduled(), group


def test_add_commands_while_running_is_refused(scheduler, log):
    group = SequentialCommandGroup(Probe("A", log))
    group.schedule()
    with pytest.raises(CommandError, match="running"):
        group.add_commands(Probe("B", log))
    group.cancel()
    group.add_commands(Probe("B", log))
    assert len(group.commands) == 2


# ------------------------------------------------------------------------------- parallel


def test_parallel_ends_when_all_members_have_finished(scheduler, log):
    group = ParallelCommandGroup(Probe("A", log, finish_after=1), Probe("B", log, finish_after=3))
    group.schedule()
    scheduler.run()
    assert log == ["A.init", "B.init", "A.exec", "A.end(False)", "B.exec"]
    scheduler.run()
    assert log[-1] == "B.exec"  # A is not executed again
    scheduler.run()
    assert log[-2:] == ["B.exec", "B.end(False)"]
    assert not group.is_scheduled()


def test_parallel_of_instants_completes_in_one_run(scheduler):
    calls = []
    group = ParallelCommandGroup(InstantCommand(lambda: calls.append(1)), InstantCommand())
    group.schedule()
    scheduler.run()
    assert calls == [1] and not group.is_scheduled()


def test_parallel_interrupted_ends_only_running_members(scheduler, log):
    group = ParallelCommandGroup(Probe("A", log, finish_after=1), Probe("B", log))
    group.schedule()
    scheduler.run()
    group.cancel()
    assert log.count("A.end(False)") == 1 and "A.end(True)" not in log
    assert log[-1] == "B.end(True)"


# ----------------------------------------------------------------------------------- race


def test_race_ends_all_when_one_finishes(scheduler, log):
    group = ParallelRaceGroup(Probe("A", log), Probe("B", log, finish_after=2), Probe("C", log))
    group.schedule()
    scheduler.run()
    log.clear()
    scheduler.run()
    # every member executes in the finishing loop; then the finisher ends normally
    assert log == ["A.exec", "B.exec", "C.exec", "A.end(True)", "B.end(False)", "C.end(True)"]
    assert not group.is_scheduled()


def test_race_interrupted_interrupts_every_member(scheduler, log):
    group = ParallelRaceGroup(Probe("A", log), Probe("B", log))
    group.schedule()
    group.cancel()
    assert log[-2:] == ["A.end(True)", "B.end(True)"]


def test_race_with_instant_member_finishes_on_the_first_run(scheduler, log):
    group = ParallelRaceGroup(Probe("A", log), InstantCommand())
    group.schedule()
    scheduler.run()
    assert log == ["A.init", "A.exec", "A.end(True)"]


# ------------------------------------------------------------------------------- deadline


def test_deadline_interrupts_the_others_when_it_finishes(scheduler, log):
    group = ParallelDeadlineGroup(
        Probe("D", log, finish_after=2), Probe("A", log), Probe("B", log, finish_after=1)
    )
    assert group.deadline.get_name() == "D"
    group.schedule()
    assert log == ["D.init", "A.init", "B.init"]
    scheduler.run()
    assert log[3:] == ["D.exec", "A.exec", "B.exec", "B.end(False)"]
    log.clear()
    scheduler.run()
    assert log == ["D.exec", "D.end(False)", "A.exec", "A.end(True)"]
    assert not group.is_scheduled()


def test_deadline_keeps_running_after_the_others_finish(scheduler, log):
    group = ParallelDeadlineGroup(Probe("D", log, finish_after=3), Probe("A", log, finish_after=1))
    group.schedule()
    scheduler.run()
    scheduler.run()
    assert group.is_scheduled()
    scheduler.run()
    assert not group.is_scheduled()
    assert log.count("A.exec") == 1 and log.count("D.exec") == 3


def test_deadline_interrupted_interrupts_all_running(scheduler, log):
    group = ParallelDeadlineGroup(Probe("D", log), Probe("A", log))
    group.schedule()
    scheduler.run()
    group.cancel()
    assert log[-2:] == ["D.end(True)", "A.end(True)"]


def test_deadline_instant_deadline_finishes_on_first_run(scheduler, log):
    group = ParallelDeadlineGroup(InstantCommand(), Probe("A", log))
    group.schedule()
    scheduler.run()
    assert log == ["A.init", "A.exec", "A.end(True)"]
    assert not group.is_scheduled()


# ------------------------------------------------------------------------- group flags


def test_group_requires_the_union_of_member_requirements(log):
    arm, claw, lift = Part("arm"), Part("claw"), Part("lift")
    group = SequentialCommandGroup(Probe("A", log, arm), Probe("B", log, arm, claw))
    assert set(group.get_requirements()) == {arm, claw}
    race = ParallelRaceGroup(Probe("C", log, claw), Probe("L", log, lift))
    assert set(race.get_requirements()) == {claw, lift}


@pytest.mark.parametrize(
    "make",
    [
        lambda *c: SequentialCommandGroup(*c),
        lambda *c: ParallelCommandGroup(*c),
        lambda *c: ParallelRaceGroup(*c),
        lambda *c: ParallelDeadlineGroup(*c),
    ],
    ids=["sequential", "parallel", "race", "deadline"],
)
def test_group_flags_follow_members(make, log):
    both = make(Probe("A", log, when_disabled=True), Probe("B", log, when_disabled=True))
    assert both.runs_when_disabled()
    one = make(Probe("C", log, when_disabled=True), Probe("D", log))
    assert not one.runs_when_disabled()
    incoming = make(
        Probe("E", log, behavior=CANCEL_INCOMING), Probe("F", log, behavior=CANCEL_INCOMING)
    )
    assert incoming.get_interruption_behavior() is CANCEL_INCOMING
    mixed = make(Probe("G", log, behavior=CANCEL_INCOMING), Probe("H", log))
    assert mixed.get_interruption_behavior() is CANCEL_SELF


def test_group_interrupted_by_a_command_requiring_a_member_subsystem(scheduler, log):
    arm, claw = Part("arm"), Part("claw")
    group = ParallelCommandGroup(Probe("A", log, arm), Probe("C", log, claw))
    group.schedule()
    Probe("X", log, claw).schedule()
    assert log[-3:] == ["A.end(True)", "C.end(True)", "X.init"]


# ---------------------------------------------------------------------------------- repeat


def test_repeat_restarts_the_member_each_loop_after_it_finishes(scheduler, log):
    repeat = RepeatCommand(Probe("A", log, finish_after=2))
    repeat.schedule()
    for _ in range(4):
        scheduler.run()
    assert log == [
        "A.init", "A.exec", "A.exec", "A.end(False)",
        "A.init", "A.exec", "A.exec", "A.end(False)",
    ]  # fmt: skip
    scheduler.run()
    repeat.cancel()
    assert log[-3:] == ["A.init", "A.exec", "A.end(True)"]


def test_repeat_interrupted_right_after_member_finished_does_not_end_twice(scheduler, log):
    repeat = Probe("A", log, finish_after=1).repeatedly()
    repeat.schedule()
    scheduler.run()
    repeat.cancel()
    assert log == ["A.init", "A.exec", "A.end(False)"]


def test_repeat_of_instant_command_runs_once_per_loop(scheduler):
    calls = []
    InstantCommand(lambda: calls.append(1)).repeatedly().schedule()
    for _ in range(3):
        scheduler.run()
    # at schedule; the first loop ends it; each later loop restarts it
    assert calls == [1, 1, 1]


def test_perpetual_ignores_is_finished(scheduler, log):
    cmd = PerpetualCommand(Probe("A", log, finish_after=1))
    cmd.schedule()
    for _ in range(3):
        scheduler.run()
    assert log == ["A.init", "A.exec", "A.exec", "A.exec"]
    assert cmd.is_scheduled()
    assert Probe("B", log).perpetually().is_finished() is False


# ------------------------------------------------------------------------ conditional


@pytest.mark.parametrize("flag", [True, False])
def test_conditional_runs_the_chosen_branch(scheduler, log, flag):
    arm, claw = Part("arm"), Part("claw")
    cmd = ConditionalCommand(
        Probe("T", log, arm, finish_after=1), Probe("F", log, claw, finish_after=1), lambda: flag
    )
    assert set(cmd.get_requirements()) == {arm, claw}
    cmd.schedule()
    scheduler.run()
    name = "T" if flag else "F"
    assert log == [f"{name}.init", f"{name}.exec", f"{name}.end(False)"]
    assert cmd.selected.get_name() == name


def test_condition_is_evaluated_at_each_start(scheduler, log):
    state = {"flag": True}
    cmd = ConditionalCommand(
        Probe("T", log, finish_after=1), Probe("F", log, finish_after=1), lambda: state["flag"]
    )
    cmd.schedule()
    scheduler.run()
    state["flag"] = False
    cmd.schedule()
    scheduler.run()
    assert [e for e in log if e.endswith("init")] == ["T.init", "F.init"]


def test_select_runs_the_selected_command(scheduler, log):
    choice = {"key": "b"}
    cmd = SelectCommand(
        lambda: choice["key"], {"a": Probe("A", log, finish_after=1), "b": Probe("B", log)}
    )
    cmd.schedule()
    scheduler.run()
    cmd.cancel()
    assert log == ["B.init", "B.exec", "B.end(True)"]


def test_select_accepts_commands2_argument_order_too(scheduler, log):
    cmd = SelectCommand({1: Probe("A", log, finish_after=1)}, lambda: 1)
    cmd.schedule()
    assert log == ["A.init"]


def test_select_unknown_key_names_it(scheduler, log):
    cmd = SelectCommand(lambda: "zz", {"a": Probe("A", log)})
    with pytest.raises(CommandError, match="'zz'.*'a'"):
        cmd.schedule()


# ------------------------------------------------------------------------------- proxies


def test_schedule_command_forks_and_finishes_at_once(scheduler, log):
    arm = Part("arm")
    forked = Probe("A", log, arm)
    fork = ScheduleCommand(forked)
    assert set(fork.get_requirements()) == set()
    group = SequentialCommandGroup(fork, Probe("B", log, finish_after=1))
    group.schedule()
    assert forked.is_scheduled()
    assert log == ["A.init"]
    scheduler.run()  # the fork finishes, B initializes
    scheduler.run()  # B finishes; A runs on
    assert not group.is_scheduled()
    assert forked.is_scheduled()


def test_proxy_runs_the_command_separately_and_waits_for_it(scheduler, log):
    arm = Part("arm")
    inner = Probe("A", log, arm, finish_after=2)
    group = SequentialCommandGroup(inner.as_proxy(), Probe("B", log, finish_after=1))
    assert set(group.get_requirements()) == set()
    group.schedule()
    assert inner.is_scheduled()
    assert not inner.is_composed()
    scheduler.run()
    assert group.is_scheduled()
    scheduler.run()  # A finishes here
    scheduler.run()  # the proxy sees that and the group moves on to B
    assert "B.init" in log and log.index("A.end(False)") < log.index("B.init")


def test_proxy_started_inside_a_loop_waits_for_its_deferred_command(scheduler, log):
    inner = Probe("A", log, finish_after=2)
    group = SequentialCommandGroup(InstantCommand(), ProxyCommand(inner))
    group.schedule()
    scheduler.run()  # the proxy starts mid-loop; A is scheduled after the loop
    assert inner.is_scheduled() and group.is_scheduled()


def test_proxy_interrupted_cancels_the_proxied_command(scheduler, log):
    inner = Probe("A", log)
    proxy = ProxyCommand(lambda: inner)
    proxy.schedule()
    scheduler.run()
    proxy.cancel()
    assert log[-1] == "A.end(True)"
    assert not inner.is_scheduled()


def test_deferred_command_builds_its_command_at_start(scheduler, log):
    arm = Part("arm")
    built = []

    def make():
        cmd = Probe(f"C{len(built)}", log, finish_after=1)
        built.append(cmd)
        return cmd

    deferred = DeferredCommand(make, arm)
    assert built == [] and set(deferred.get_requirements()) == {arm}
    deferred.schedule()
    scheduler.run()
    deferred.schedule()
    scheduler.run()
    assert log == ["C0.init", "C0.exec", "C0.end(False)", "C1.init", "C1.exec", "C1.end(False)"]
    assert built[0].is_composed()


def test_wait_command_in_a_sequence(scheduler, sim_clock, log):
    group = WaitCommand(1.0).and_then(Probe("A", log, finish_after=1))
    group.schedule()
    for _ in range(3):
        sim_clock.advance(0.25)
        scheduler.run()
    assert log == []
    sim_clock.advance(0.25)  # 1.0 s after the start
    scheduler.run()
    assert log == ["A.init"]
    scheduler.run()
    assert log == ["A.init", "A.exec", "A.end(False)"]
