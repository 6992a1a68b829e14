"""Property test: random schedule / cancel / run sequences keep the scheduler consistent.

Commands have random requirements, interruption behaviours and lifetimes, and some of them
schedule or cancel other commands from inside initialize / execute / end. Whatever happens:
every end() matches exactly one initialize(), scheduled commands hold disjoint requirements,
and the subsystem -> command map agrees with the scheduled set.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robotlib.command import (
    Command,
    CommandError,
    CommandScheduler,
    InterruptionBehavior,
    Subsystem,
)

N_SUBSYSTEMS = 3
N_COMMANDS = 6


class Part(Subsystem):
    pass


class Chaotic(Command):
    def __init__(self, spec: dict, pool: list[Command], parts: list[Part]) -> None:
        self.spec = spec
        self.pool = pool
        self.add_requirements(*(parts[i] for i in spec["requires"]))
        self.active = False
        self.inits = 0
        self.ends = 0
        self.executes = 0

    def _side_effect(self, phase: str) -> None:
        action = self.spec.get(phase)
        if action is None:
            return
        kind, target = action
        other = self.pool[target]
        if kind == "schedule":
            other.schedule()
        else:
            other.cancel()

    def initialize(self) -> None:
        assert not self.active, "initialize() while already running"
        assert self.is_scheduled()
        self.active = True
        self.inits += 1
        self.executes = 0
        self._side_effect("on_init")

    def execute(self) -> None:
        assert self.active
        self.executes += 1
        self._side_effect("on_execute")

    def is_finished(self) -> bool:
        life = self.spec["life"]
        return life is not None and self.executes >= life

    def end(self, interrupted: bool) -> None:
        assert self.active, "end() without a matching initialize()"
        self.active = False
        self.ends += 1
        self._side_effect("on_end")

    def get_interruption_behavior(self) -> InterruptionBehavior:
        return self.spec["behavior"]


side_effect = st.none() | st.tuples(
    st.sampled_from(["schedule", "cancel"]), st.integers(0, N_COMMANDS - 1)
)
command_spec = st.fixed_dictionaries(
    {
        "requires": st.sets(st.integers(0, N_SUBSYSTEMS - 1), max_size=2),
        "behavior": st.sampled_from(list(InterruptionBehavior)),
        "life": st.none() | st.integers(1, 3),
        "on_init": side_effect,
        "on_execute": side_effect,
        "on_end": side_effect,
    }
)
operation = st.tuples(
    st.sampled_from(["schedule", "cancel", "run", "run", "cancel_all", "default"]),
    st.integers(0, N_COMMANDS - 1),
)


def check_invariants(scheduler: CommandScheduler, pool: list[Chaotic], parts: list[Part]) -> None:
    scheduled = scheduler.get_scheduled_commands()
    for cmd in pool:
        assert cmd.active == (cmd in scheduled)
        assert cmd.inits - cmd.ends == (1 if cmd.active else 0)
    held: set[Subsystem] = set()
    for cmd in scheduled:
        reqs = set(cmd.get_requirements())
        assert not (reqs & held), "two scheduled commands share a subsystem"
        held |= reqs
        for part in reqs:
            assert scheduler.requiring(part) is cmd
    for part in parts:
        holder = scheduler.requiring(part)
        assert holder is None or holder in scheduled


@settings(max_examples=150, deadline=None)
@given(
    specs=st.lists(command_spec, min_size=N_COMMANDS, max_size=N_COMMANDS),
    ops=st.lists(operation, max_size=40),
)
def test_random_scheduling_keeps_the_scheduler_consistent(specs, ops):
    CommandScheduler.reset_instance()
    scheduler = CommandScheduler.get_instance()
    parts = [Part() for _ in range(N_SUBSYSTEMS)]
    pool: list[Chaotic] = []
    pool.extend(Chaotic(spec, pool, parts) for spec in specs)
    for op, index in ops:
        cmd = pool[index]
        try:
            if op == "schedule":
                cmd.schedule()
            elif op == "cancel":
                cmd.cancel()
            elif op == "cancel_all":
                scheduler.cancel_all()
            elif op == "default":
                reqs = list(cmd.get_requirements())
                if reqs and cmd.get_interruption_behavior() is InterruptionBehavior.CANCEL_SELF:
                    scheduler.set_default_command(reqs[0], cmd)
            else:
                scheduler.run()
        except CommandError as exc:  # e.g. a command whose init cancels it and end restarts it
            assert "runaway" in str(exc)
        check_invariants(scheduler, pool, parts)


def test_runaway_scheduling_loop_is_reported_not_hung():
    class Restless(Command):
        def initialize(self):
            self.cancel()

        def end(self, interrupted):
            self.schedule()

    with pytest.raises(CommandError, match="runaway.*Restless"):
        Restless().schedule()
    CommandScheduler.get_instance().run()  # the scheduler is still usable
