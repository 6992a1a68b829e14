"""CommandScheduler: lifecycle, requirements, interruption, default commands, hooks, modes."""

from __future__ import annotations

import pytest
from command_probes import CANCEL_INCOMING, Part, Probe

from robotlib.command import (
    Command,
    CommandError,
    CommandScheduler,
    IllegalCommandUse,
    InstantCommand,
    RunCommand,
    Subsystem,
    WaitCommand,
)

# ------------------------------------------------------------------------------- lifecycle


def test_lifecycle_initialize_on_schedule_execute_per_run_end_on_finish(scheduler, log):
    cmd = Probe("A", log, finish_after=2)
    cmd.schedule()
    assert log == ["A.init"] and cmd.is_scheduled()
    scheduler.run()
    assert log == ["A.init", "A.exec"] and cmd.is_scheduled()
    scheduler.run()
    assert log == ["A.init", "A.exec", "A.exec", "A.end(False)"]
    assert not cmd.is_scheduled()
    scheduler.run()
    assert log[-1] == "A.end(False)"


def test_scheduling_twice_is_a_no_op(scheduler, log):
    cmd = Probe("A", log)
    scheduler.schedule(cmd, cmd)
    cmd.schedule()
    assert log == ["A.init"]


def test_cancel_ends_interrupted_and_cancelling_unscheduled_is_harmless(scheduler, log):
    cmd = Probe("A", log)
    cmd.cancel()
    assert log == []
    cmd.schedule()
    cmd.cancel()
    assert log == ["A.init", "A.end(True)"]
    assert not cmd.is_scheduled()
    cmd.cancel()
    assert log == ["A.init", "A.end(True)"]


def test_is_scheduled_with_several_commands_means_all(scheduler, log):
    a, b = Probe("A", log), Probe("B", log)
    a.schedule()
    assert scheduler.is_scheduled(a)
    assert not scheduler.is_scheduled(a, b)
    b.schedule()
    assert scheduler.is_scheduled(a, b)
    assert scheduler.get_scheduled_commands() == (a, b)


def test_commands_execute_in_schedule_order(scheduler, log):
    a, b, c = Probe("A", log), Probe("B", log), Probe("C", log)
    scheduler.schedule(b, a, c)
    log.clear()
    scheduler.run()
    assert log == ["B.exec", "A.exec", "C.exec"]


def test_schedule_rejects_non_commands(scheduler):
    with pytest.raises(CommandError, match="expected a Command"):
        scheduler.schedule(lambda: None)
    with pytest.raises(CommandError, match="expected a Command"):
        scheduler.cancel(None)


def test_run_order_periodic_then_triggers_then_commands_then_defaults(scheduler, log):
    Part("drive", log)
    arm = Part("arm", log)
    Probe("running", log).schedule()
    arm.set_default_command(Probe("arm_default", log, arm))
    log.clear()
    scheduler.get_default_button_loop().bind(lambda: log.append("poll"))
    scheduler.run()
    assert log == ["drive.periodic", "arm.periodic", "poll", "running.exec", "arm_default.init"]


def test_simulation_periodic_only_in_simulation_mode(scheduler, log):
    Part("p", log)
    scheduler.run()
    assert log == ["p.periodic"]
    scheduler.set_simulation(True)
    assert scheduler.is_simulation()
    scheduler.run()
    assert log == ["p.periodic", "p.periodic", "p.sim"]


def test_run_from_inside_a_command_is_refused(scheduler):
    errors = []

    def nested():
        try:
            scheduler.run()
        except CommandError as exc:
            errors.append(exc)

    RunCommand(nested).schedule()
    scheduler.run()
    assert len(errors) == 1


def test_scheduler_recovers_after_a_command_raises(scheduler, log):
    def boom():
        raise RuntimeError("boom")

    bad = RunCommand(boom)
    bad.schedule()
    with pytest.raises(RuntimeError):
        scheduler.run()
    bad.cancel()
    good = Probe("good", log, finish_after=1)
    good.schedule()
    scheduler.run()
    assert log == ["good.init", "good.exec", "good.end(False)"]


# ---------------------------------------------------------------------------- requirements


def test_incoming_command_interrupts_cancel_self_holder(scheduler, log):
    arm = Part("arm")
    a = Probe("A", log, arm)
    b = Probe("B", log, arm)
    a.schedule()
    b.schedule()
    assert log == ["A.init", "A.end(True)", "B.init"]
    assert scheduler.requiring(arm) is b
    assert arm.get_current_command() is b
    assert not a.is_scheduled()


def test_cancel_incoming_holder_refuses_the_newcomer(scheduler, log):
    arm = Part("arm")
    a = Probe("A", log, arm, behavior=CANCEL_INCOMING)
    b = Probe("B", log, arm)
    a.schedule()
    b.schedule()
    assert log == ["A.init"]
    assert a.is_scheduled() and not b.is_scheduled()
    assert scheduler.requiring(arm) is a


def test_newcomer_interrupts_every_holder_of_its_requirements(scheduler, log):
    arm, claw, lift = Part("arm"), Part("claw"), Part("lift")
    a = Probe("A", log, arm)
    c = Probe("C", log, claw)
    free = Probe("L", log, lift)
    scheduler.schedule(a, c, free)
    both = Probe("AC", log, arm, claw)
    both.schedule()
    assert log[-3:] == ["A.end(True)", "C.end(True)", "AC.init"]
    assert free.is_scheduled()
    assert scheduler.requiring(arm) is both and scheduler.requiring(claw) is both


def test_one_cancel_incoming_holder_protects_all_holders(scheduler, log):
    arm, claw = Part("arm"), Part("claw")
    a = Probe("A", log, arm)
    c = Probe("C", log, claw, behavior=CANCEL_INCOMING)
    scheduler.schedule(a, c)
    Probe("AC", log, arm, claw).schedule()
    assert log == ["A.init", "C.init"]
    assert scheduler.is_scheduled(a, c)


def test_requirements_are_released_when_a_command_finishes(scheduler, log):
    arm = Part("arm")
    a = Probe("A", log, arm, finish_after=1)
    a.schedule()
    scheduler.run()
    assert scheduler.requiring(arm) is None
    Probe("B", log, arm).schedule()
    assert log[-1] == "B.init"


def test_add_requirements_rejects_non_subsystems(log):
    cmd = Probe("A", log)
    with pytest.raises(CommandError, match="Subsystem"):
        cmd.add_requirements("arm")


def test_requirements_changed_while_scheduled_do_not_corrupt_the_scheduler(scheduler, log):
    arm, claw = Part("arm"), Part("claw")
    a = Probe("A", log, arm)
    a.schedule()
    a.add_requirements(claw)  # too late for this run: the scheduler keeps what it reserved
    a.cancel()
    assert scheduler.requiring(arm) is None and scheduler.requiring(claw) is None


# ------------------------------------------------------------------------ default commands


def test_default_command_runs_when_idle_and_resumes_after_interruption(scheduler, log):
    arm = Part("arm")
    default = Probe("D", log, arm)
    arm.set_default_command(default)
    assert arm.get_default_command() is default
    scheduler.run()
    assert log == ["D.init"]
    scheduler.run()
    assert log == ["D.init", "D.exec"]
    other = Probe("X", log, arm, finish_after=2)
    other.schedule()
    assert log[-2:] == ["D.end(True)", "X.init"]
    scheduler.run()
    assert log[-1] == "X.exec"
    scheduler.run()  # X finishes; the default command is scheduled again in the same run
    assert log[-3:] == ["X.exec", "X.end(False)", "D.init"]
    scheduler.run()
    assert log[-1] == "D.exec"


def test_default_command_is_not_scheduled_while_another_command_requires_it(scheduler, log):
    arm = Part("arm")
    Probe("X", log, arm).schedule()
    arm.set_default_command(Probe("D", log, arm))
    scheduler.run()
    scheduler.run()
    assert "D.init" not in log


def test_default_command_must_require_its_subsystem(log):
    arm = Part("arm")
    with pytest.raises(IllegalCommandUse, match="'D'.*must require.*'arm'"):
        arm.set_default_command(Probe("D", log))


def test_replacing_a_running_default_command_cancels_the_old_one(scheduler, log):
    arm = Part("arm")
    arm.set_default_command(Probe("D1", log, arm))
    scheduler.run()
    arm.set_default_command(Probe("D2", log, arm))
    assert log == ["D1.init", "D1.end(True)"]
    scheduler.run()
    assert log[-1] == "D2.init"


def test_remove_default_command_cancels_it(scheduler, log):
    arm = Part("arm")
    arm.set_default_command(Probe("D", log, arm))
    scheduler.run()
    arm.remove_default_command()
    assert arm.get_default_command() is None
    assert log == ["D.init", "D.end(True)"]
    scheduler.run()
    assert log == ["D.init", "D.end(True)"]


def test_cancel_incoming_default_command_warns(log):
    arm = Part("arm")
    with pytest.warns(UserWarning, match="CANCEL_INCOMING"):
        arm.set_default_command(Probe("D", log, arm, behavior=CANCEL_INCOMING))


def test_finishing_default_command_is_rescheduled_each_time(scheduler, log):
    arm = Part("arm")
    arm.set_default_command(Probe("D", log, arm, finish_after=1))
    for _ in range(3):
        scheduler.run()
    assert log == ["D.init", "D.exec", "D.end(False)", "D.init", "D.exec", "D.end(False)", "D.init"]


# ----------------------------------------------------------------------------- subsystems


def test_subsystems_register_on_construction_even_without_super_init(scheduler):
    class Bare(Subsystem):
        def __init__(self):
            self.ready = True  # no super().__init__()

    bare = Bare()
    assert bare in scheduler.get_subsystems()
    assert bare.get_name() == "Bare"


def test_unregistered_subsystem_no_longer_runs_periodic(scheduler, log):
    part = Part("p", log)
    scheduler.unregister_subsystem(part)
    scheduler.run()
    assert log == []
    assert part not in scheduler.get_subsystems()
    part.register()
    scheduler.run()
    assert log == ["p.periodic"]


def test_log_values_defaults_to_empty_mapping():
    values = Part("p").log_values()
    assert dict(values) == {}


def test_subsystem_factories_require_the_subsystem(scheduler):
    arm = Part("arm")
    calls = []
    for cmd in (
        arm.run_once(lambda: calls.append("once")),
        arm.run(lambda: calls.append("run")),
        arm.start_end(lambda: calls.append("start"), lambda: calls.append("end")),
        arm.run_end(lambda: calls.append("run"), lambda: calls.append("end")),
    ):
        assert set(cmd.get_requirements()) == {arm}
    cmd = arm.run_end(lambda: calls.append("run"), lambda: calls.append("stop"))
    cmd.schedule()
    scheduler.run()
    cmd.cancel()
    assert calls == ["run", "stop"]


# ---------------------------------------------------------------------------------- hooks


def test_hooks_are_called_after_the_command_method_in_order(scheduler, log):
    scheduler.on_command_initialize(lambda c: log.append(f"hook.init {c.get_name()}"))
    scheduler.on_command_execute(lambda c: log.append(f"hook.exec {c.get_name()}"))
    scheduler.on_command_finish(lambda c: log.append(f"hook.finish {c.get_name()}"))
    scheduler.on_command_interrupt(lambda c: log.append(f"hook.interrupt {c.get_name()}"))
    a = Probe("A", log, finish_after=1)
    b = Probe("B", log)
    scheduler.schedule(a, b)
    scheduler.run()
    b.cancel()
    assert log == [
        "A.init",
        "hook.init A",
        "B.init",
        "hook.init B",
        "A.exec",
        "hook.exec A",
        "A.end(False)",
        "hook.finish A",
        "B.exec",
        "hook.exec B",
        "B.end(True)",
        "hook.interrupt B",
    ]


def test_interrupt_hook_with_two_parameters_receives_the_interruptor(scheduler, log):
    seen = []
    scheduler.on_command_interrupt(lambda cmd, by: seen.append((cmd.get_name(), by)))
    arm = Part("arm")
    a, b = Probe("A", log, arm), Probe("B", log, arm)
    a.schedule()
    b.schedule()
    b.cancel()
    assert seen == [("A", b), ("B", None)]


def test_hooks_reject_non_callables(scheduler):
    with pytest.raises(CommandError):
        scheduler.on_command_execute("not callable")


# ------------------------------------------------------------------- re-entrant scheduling


def test_cancel_self_from_execute_ends_once_after_the_loop(scheduler, log):
    class SelfCancel(Probe):
        def execute(self):
            super().execute()
            self.cancel()
            assert self.is_scheduled()  # still running until the loop is done

    a = SelfCancel("A", log)
    b = Probe("B", log)
    scheduler.schedule(a, b)
    scheduler.run()
    assert log == ["A.init", "B.init", "A.exec", "B.exec", "A.end(True)"]
    scheduler.run()
    assert log[-1] == "B.exec"


def test_cancel_other_from_execute(scheduler, log):
    b = Probe("B", log)

    class Killer(Probe):
        def execute(self):
            super().execute()
            b.cancel()

    scheduler.schedule(Killer("K", log), b)
    scheduler.run()
    assert log[-1] == "B.end(True)"
    assert not b.is_scheduled()


def test_cancel_that_finishes_in_same_loop_ends_only_once(scheduler, log):
    class CancelAndFinish(Probe):
        def execute(self):
            super().execute()
            self.cancel()

    CancelAndFinish("A", log, finish_after=1).schedule()
    scheduler.run()
    assert log == ["A.init", "A.exec", "A.end(False)"]


def test_schedule_from_execute_initializes_after_the_loop(scheduler, log):
    later = Probe("L", log)
    seen = []

    class Spawner(Probe):
        def execute(self):
            super().execute()
            later.schedule()
            seen.append(later.is_scheduled())

    scheduler.schedule(Spawner("S", log))
    scheduler.run()
    assert log == ["S.init", "S.exec", "L.init"]
    assert seen == [False]  # deferred until every command has executed
    scheduler.run()
    assert log[-2:] == ["S.exec", "L.exec"]


def test_cancel_all_from_inside_a_command(scheduler, log):
    class Stopper(Probe):
        def execute(self):
            super().execute()
            scheduler.cancel_all()

    scheduler.schedule(Probe("A", log), Stopper("S", log), Probe("B", log))
    scheduler.run()
    assert scheduler.get_scheduled_commands() == ()
    assert sorted(e for e in log if "end" in e) == ["A.end(True)", "B.end(True)", "S.end(True)"]


def test_hook_that_schedules_is_deferred(scheduler, log):
    follow = Probe("F", log)
    scheduler.on_command_finish(lambda c: follow.schedule() if c is not follow else None)
    Probe("A", log, finish_after=1).schedule()
    scheduler.run()
    assert log == ["A.init", "A.exec", "A.end(False)", "F.init"]


# ---------------------------------------------------------------------------- enable/disable


def test_disable_cancels_commands_that_do_not_run_disabled(scheduler, log):
    a = Probe("A", log)
    keep = Probe("K", log, when_disabled=True)
    scheduler.schedule(a, keep)
    scheduler.disable()
    assert not scheduler.is_enabled()
    assert log == ["A.init", "K.init", "A.end(True)"]
    scheduler.run()
    assert log[-1] == "K.exec"


def test_while_disabled_scheduling_is_ignored_unless_runs_when_disabled(scheduler, log):
    scheduler.disable()
    a = Probe("A", log)
    a.schedule()
    assert not a.is_scheduled()
    ok = InstantCommand(lambda: log.append("instant")).ignoring_disable(True)
    ok.schedule()
    assert log == ["instant"]
    scheduler.enable()
    a.schedule()
    assert a.is_scheduled()


def test_default_commands_wait_while_disabled(scheduler, log):
    arm = Part("arm")
    arm.set_default_command(Probe("D", log, arm))
    scheduler.disable()
    scheduler.run()
    assert log == []
    scheduler.enable()
    scheduler.run()
    assert log == ["D.init"]


def test_subsystem_periodic_still_runs_while_disabled(scheduler, log):
    Part("p", log)
    scheduler.disable()
    scheduler.run()
    assert log == ["p.periodic"]


def test_wait_command_runs_when_disabled(scheduler, sim_clock):
    wait = WaitCommand(1.0)
    scheduler.disable()
    wait.schedule()
    assert wait.is_scheduled()


# ---------------------------------------------------------------------------- singleton


def test_get_instance_is_a_singleton_and_reset_replaces_it(scheduler):
    assert CommandScheduler.get_instance() is scheduler
    CommandScheduler.reset_instance()
    assert CommandScheduler.get_instance() is not scheduler


def test_reset_forgets_commands_subsystems_hooks_and_bindings(log):
    old = CommandScheduler.get_instance()
    arm = Part("arm", log)
    arm.set_default_command(Probe("D", log, arm))
    Probe("A", log).schedule()
    old.on_command_execute(lambda c: log.append("hook"))
    from robotlib.command import Trigger

    Trigger(lambda: True).on_false(Probe("T", log))
    CommandScheduler.reset_instance()
    new = CommandScheduler.get_instance()
    log.clear()
    new.run()
    assert log == []
    assert new.get_subsystems() == () and new.get_scheduled_commands() == ()
    assert new.get_default_command(arm) is None
    assert len(new.get_default_button_loop()) == 0


def test_clock_is_monotonic_by_default_and_settable(scheduler, sim_clock):
    from robotlib.clock import MonotonicClock, SimClock

    assert isinstance(CommandScheduler().clock, MonotonicClock)
    assert scheduler.clock is sim_clock
    other = SimClock(5.0)
    scheduler.clock = other
    assert scheduler.clock is other
    with pytest.raises(CommandError, match="now"):
        scheduler.set_clock(object())


def test_command_names(log):
    assert InstantCommand().get_name() == "InstantCommand"
    cmd = Probe("A", log)
    assert cmd.get_name() == "A"
    renamed = cmd.with_name("Renamed")
    assert renamed.get_name() == "Renamed" and cmd.get_name() == "A"
    assert "Renamed" in repr(renamed)


def test_dataclass_commands_and_subsystems_get_a_clear_error():
    from dataclasses import dataclass

    @dataclass
    class Arm(Subsystem):
        speed: float = 0.0

    with pytest.raises(CommandError, match="eq=False"):
        Arm()

    @dataclass(eq=False)
    class Claw(Subsystem):
        speed: float = 0.0

    claw = Claw()
    assert claw in CommandScheduler.get_instance().get_subsystems()

    @dataclass
    class Move(Command):
        distance: float = 1.0

    with pytest.raises(CommandError, match="Move is unhashable"):
        Move().schedule()
