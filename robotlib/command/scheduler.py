"""``CommandScheduler``: runs commands, arbitrates subsystems, polls triggers.

One instance per opmode: ``CommandScheduler.get_instance()`` returns it and
``CommandScheduler.reset_instance()`` replaces it with a fresh one, forgetting every command,
subsystem, default command, composition, trigger binding and hook of the old one. At opmode stop
the opmode layer calls ``shutdown()`` first, which ends every running command and refuses new
ones, then ``reset_instance()``.

Re-entrancy: ``schedule`` and ``cancel`` called from inside a command's ``initialize``,
``execute`` or ``end`` (or from a hook) are queued and carried out, in order, as soon as the
scheduler operation in progress is complete; during ``run()`` that is right after every scheduled
command has executed, before default commands are scheduled. Nothing recurses, and a command's
``end`` is called exactly once per ``initialize``.

Exceptions: an exception raised by a command or hook propagates out of the scheduler operation
(``run``, ``schedule``, ``cancel``, ...) that called it, and the requests queued so far in that
operation are dropped, never carried out later. ``cancel`` (with several commands),
``cancel_all``, ``disable`` and ``shutdown`` end every command they are given even if an
``end()`` raises, then re-raise the first exception (later ones are added to it as notes).
"""

from __future__ import annotations

import warnings
import weakref
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from typing import ClassVar, Protocol, runtime_checkable

from robotlib.clock import Clock, MonotonicClock
from robotlib.command._callables import accepts
from robotlib.command.command import Command, InterruptionBehavior, label
from robotlib.command.event_loop import EventLoop
from robotlib.command.subsystem import Subsystem
from robotlib.errors import CommandError, CommandInputError, IllegalCommandUse

CommandHook = Callable[[Command], object]
InterruptHook = Callable[..., object]

_SCHEDULE = True
_CANCEL = False
_MAX_DEFERRED = 10_000
"""Deferred requests carried out in one go before the scheduler declares a runaway loop."""


@runtime_checkable
class LogSource(Protocol):
    """Something that adds to the run's record besides the subsystems: ``log_values()`` is
    merged into each loop's log row (column -> value, as ``Subsystem.log_values``) and
    ``plot_items()`` (e.g. ``robotlib.plot_items.PlannedPath``) are drawn in the run's plot."""

    def log_values(self) -> Mapping[str, object]: ...

    def plot_items(self) -> Sequence[object]: ...


def _unhashable(item: object) -> str:
    return (
        f"{type(item).__name__} is unhashable (it defines __eq__, e.g. a @dataclass); commands "
        "and subsystems are compared by identity: use @dataclass(eq=False)"
    )


class CommandScheduler:
    """The singleton that runs commands; get it with ``CommandScheduler.get_instance()``.

    Each ``run()``: (1) every registered subsystem's ``periodic()`` (and ``simulation_periodic()``
    in simulation mode); (2) the active trigger event loop is polled, which may schedule or
    cancel commands; (3) every scheduled command executes, and those whose ``is_finished()`` is
    True end with ``end(False)``; (4) requests queued during (3) are carried out; (5) each
    registered subsystem that no command requires gets its default command scheduled.

    Step (1) is also ``run_subsystems()``, which the runner calls at the start of every loop of
    every opmode kind, so subsystems (a pose from ``create_odometry``) are current in an
    ``OpMode`` or ``LinearOpMode`` that never runs the scheduler; a ``run()`` after it skips (1),
    so ``periodic()`` runs once per loop whoever runs the scheduler.

    While disabled (``disable()``) only commands whose ``runs_when_disabled()`` is True run:
    others are cancelled and scheduling them is ignored. Timed commands read ``clock`` (set with
    ``set_clock``) when they initialize, unless given a clock of their own.
    """

    _instance: ClassVar[CommandScheduler | None] = None

    def __init__(self, clock: Clock | None = None) -> None:
        self._clock: Clock = MonotonicClock()
        if clock is not None:
            self.set_clock(clock)
        self._subsystems: dict[Subsystem, Command | None] = {}
        #: ``_subsystems`` as a tuple, and its (subsystem, default command) pairs that have one;
        #: kept by ``_subsystems_changed`` for the loop, which would otherwise copy them each run.
        self._subsystem_tuple: tuple[Subsystem, ...] = ()
        self._defaults: tuple[tuple[Subsystem, Command], ...] = ()
        self._scheduled: dict[Command, tuple[Subsystem, ...]] = {}
        #: ``_scheduled``'s commands as a tuple, kept by every change to it: ``run()`` walks a
        #: snapshot of them every loop, and a copy a loop costs as much as a command's execute.
        self._scheduled_tuple: tuple[Command, ...] = ()
        self._requirements: dict[Subsystem, Command] = {}
        self._composed: weakref.WeakSet[Command] = weakref.WeakSet()
        self._default_loop = EventLoop()
        self._active_loop = self._default_loop
        self._enabled = True
        self._shut_down = False
        self._simulation = False
        self._depth = 0
        self._in_run = False
        self._subsystems_ran = False
        self._pending: deque[tuple[bool, Command, Command | None]] = deque()
        self._init_hooks: list[CommandHook] = []
        self._execute_hooks: list[CommandHook] = []
        self._finish_hooks: list[CommandHook] = []
        self._interrupt_hooks: list[tuple[Callable[..., object], bool]] = []
        self._log_sources: dict[LogSource, None] = {}
        self._log_source_tuple: tuple[LogSource, ...] = ()

    # ----------------------------------------------------------------------------- singleton

    @classmethod
    def get_instance(cls) -> CommandScheduler:
        """The current scheduler, created on first use."""
        instance = cls._instance
        if instance is None:
            instance = cls._instance = cls()
        return instance

    @classmethod
    def reset_instance(cls) -> None:
        """Forget the current scheduler and everything it knew; the next use creates a new one.

        Running commands are dropped without ``end()``. At opmode stop, ``CommandOpMode`` and
        the runner call ``shutdown()`` on the instance first, so that every command ends.
        """
        cls._instance = None

    def shutdown(self) -> None:
        """Stop this scheduler for good (opmode stop): end every command, accept no new ones.

        From the call on, ``schedule`` ignores every command, also ones scheduled from inside
        the ``end()`` being called now (for example by a ``finally_do`` action) or by triggers
        and default commands in a later ``run()``. Every scheduled command is then ended with
        ``end(True)`` and the interrupt hooks, whatever its interruption behaviour, each even if
        an earlier ``end()`` raises; the first exception is re-raised once all have ended.
        Queued requests are dropped. ``run()`` still calls subsystems' ``periodic()``; use
        ``reset_instance()`` for a fresh scheduler. Calling it again does nothing more.

        Raises ``CommandError`` if called from inside a command, a hook or ``run()``.
        """
        if self._in_run or self._depth:
            raise CommandError(
                "CommandScheduler.shutdown() called from inside a command, hook or run()"
            )
        self._shut_down = True
        self._pending.clear()
        try:
            self._operate(self._cancel_each, tuple(self._scheduled))
        finally:
            self._pending.clear()

    def is_shut_down(self) -> bool:
        """True once ``shutdown()`` has been called."""
        return self._shut_down

    # --------------------------------------------------------------------------------- clock

    @property
    def clock(self) -> Clock:
        """The time source timed commands and debounced triggers use by default."""
        return self._clock

    @clock.setter
    def clock(self, clock: Clock) -> None:
        self.set_clock(clock)

    def set_clock(self, clock: Clock) -> None:
        """Use ``clock`` from now on (a ``SimClock`` in simulation and tests)."""
        if not isinstance(clock, Clock):
            raise CommandInputError(f"set_clock: expected an object with now(), got {clock!r}")
        self._clock = clock

    # ---------------------------------------------------------------------------- modes

    def enable(self) -> None:
        """Run all commands again (the default state)."""
        self._enabled = True

    def disable(self) -> None:
        """Run only commands with ``runs_when_disabled()``; cancel the others now (as
        ``cancel``: each is ended even if an earlier ``end()`` raises)."""
        self._enabled = False
        self.cancel(*[c for c in self._scheduled if not c.runs_when_disabled()])

    def is_enabled(self) -> bool:
        """False between ``disable()`` and ``enable()``."""
        return self._enabled

    def set_simulation(self, simulation: bool = True) -> None:
        """In simulation mode ``run()`` also calls each subsystem's ``simulation_periodic()``."""
        self._simulation = bool(simulation)

    def is_simulation(self) -> bool:
        """True if ``run()`` calls ``simulation_periodic()``."""
        return self._simulation

    # ------------------------------------------------------------------------------- run

    def run(self) -> None:
        """One scheduler loop; see the class docstring for the order of work."""
        if self._in_run or self._depth:
            raise CommandError("CommandScheduler.run() called from inside a command, hook or run()")
        self._in_run = True
        try:
            if self._subsystems_ran:
                self._subsystems_ran = False  # run_subsystems() did step (1) for this loop
            else:
                self._periodic()
            loop = self._active_loop
            if loop._snapshot:  # no call when nothing is bound (most opmodes)
                loop.poll()
            # (3) every scheduled command executes, those finished end: one scheduler operation
            # (``_operate``'s bookkeeping written out, as run() does this every loop)
            enabled = self._enabled
            self._depth += 1
            try:
                for command in self._scheduled_tuple:
                    if command not in self._scheduled:
                        continue
                    if not enabled and not command.runs_when_disabled():
                        self._end(command, True, None)
                        continue
                    command.execute()
                    for hook in self._execute_hooks:
                        hook(command)
                    if command.is_finished():
                        self._end(command, False, None)
            except BaseException:
                self._pending.clear()  # as _operate: requests queued by a failed operation drop
                raise
            finally:
                self._depth -= 1
            if self._pending:  # (4)
                self._drain()
            for subsystem, default in self._defaults:  # (5)
                if subsystem not in self._requirements:
                    self.schedule(default)
        finally:
            self._in_run = False

    def run_subsystems(self) -> None:
        """Call every registered subsystem's ``periodic()`` (and ``simulation_periodic()`` in
        simulation mode) now: step (1) of ``run()``, which the next ``run()`` then skips.

        The runner calls it at the start of each loop, after the sensors are read and before the
        opmode's code, so an opmode of any kind sees this loop's pose.
        """
        if self._in_run or self._depth:
            raise CommandError(
                "CommandScheduler.run_subsystems() called from inside a command, hook or run()"
            )
        simulation = self._simulation  # _periodic() written out: the runner calls this every loop
        for subsystem in self._subsystem_tuple:
            subsystem.periodic()
            if simulation:
                subsystem.simulation_periodic()
        self._subsystems_ran = True

    def _periodic(self) -> None:
        simulation = self._simulation
        for subsystem in self._subsystem_tuple:
            subsystem.periodic()
            if simulation:
                subsystem.simulation_periodic()

    # -------------------------------------------------------------------------- scheduling

    def schedule(self, *commands: Command) -> None:
        """Schedule each command (see the class docstring for requirements and disabling).

        Already-scheduled commands are left alone. A command that conflicts with a running
        ``CANCEL_INCOMING`` command is not scheduled. After ``shutdown()`` nothing is scheduled.
        Raises ``IllegalCommandUse`` for a command that belongs to a composition.
        """
        for command in commands:
            self._check_command(command, "schedule")
            self._require_not_composed(command, "scheduled on its own")
        if self._shut_down:
            return
        for command in commands:
            if self._depth:
                self._pending.append((_SCHEDULE, command, None))
            else:
                self._operate(self._schedule_now, command, None)

    def cancel(self, *commands: Command) -> None:
        """Cancel each scheduled command (``end(True)``); unscheduled ones are ignored.

        Each is ended even if an earlier one's ``end()`` raises; the first exception is then
        re-raised. From inside a command the cancels are queued like any request.
        """
        for command in commands:
            self._check_command(command, "cancel")
        if self._depth:
            self._pending.extend((_CANCEL, command, None) for command in commands)
        else:
            self._operate(self._cancel_each, commands)

    def cancel_all(self) -> None:
        """Cancel every scheduled command, as ``cancel``: all are ended even if one raises.

        Commands that their ``end()`` schedules are scheduled afterwards (use ``shutdown()`` at
        opmode stop to prevent that).
        """
        self.cancel(*tuple(self._scheduled))

    def is_scheduled(self, *commands: Command) -> bool:
        """True if every one of ``commands`` is scheduled."""
        scheduled = self._scheduled
        if len(commands) == 1:
            return commands[0] in scheduled
        return all(command in scheduled for command in commands)

    def get_scheduled_commands(self) -> tuple[Command, ...]:
        """The scheduled commands, in the order they execute."""
        return self._scheduled_tuple

    def requiring(self, subsystem: Subsystem) -> Command | None:
        """The scheduled command that requires ``subsystem``, or None."""
        return self._requirements.get(subsystem)

    def _is_queued_for_schedule(self, command: Command) -> bool:
        """True if a deferred ``schedule(command)`` is waiting (used by ``ProxyCommand``)."""
        return any(op is _SCHEDULE and c is command for op, c, _ in self._pending)

    def _check_command(self, command: object, method: str) -> None:
        if not isinstance(command, Command):
            raise CommandInputError(
                f"CommandScheduler.{method}: expected a Command, got {command!r}"
            )
        if type(command).__hash__ is None:
            raise CommandInputError(_unhashable(command))

    def _operate(self, fn: Callable[..., None], *args: object) -> None:
        """Run ``fn(*args)`` as the outermost scheduler operation, then carry out the requests
        it queued; if anything raises, the queue is dropped and the exception propagates."""
        self._depth += 1
        failed = True
        try:
            fn(*args)
            failed = False
        finally:
            self._depth -= 1
            if failed:
                self._pending.clear()
        if self._pending:  # most operations queue nothing: no call to drain an empty queue
            self._drain()

    def _cancel_each(self, commands: tuple[Command, ...]) -> None:
        """End each scheduled one of ``commands`` interrupted, whatever the others' ``end()``
        raise; then re-raise the first exception, the later ones noted on it."""
        first: BaseException | None = None
        for command in commands:
            if command not in self._scheduled:
                continue
            try:
                self._end(command, True, None)
            except BaseException as exc:  # even KeyboardInterrupt: the rest must still end
                if first is None:
                    first = exc
                elif exc is not first:
                    first.add_note(
                        f"then ending {command.get_name()!r} also raised "
                        f"{type(exc).__name__}: {exc}"
                    )
        if first is not None:
            raise first

    def _drain(self) -> None:
        pending = self._pending
        done = 0
        failed = True
        try:
            while pending:
                done += 1
                if done > _MAX_DEFERRED:
                    recent = [c.get_name() for _, c, _ in list(pending)[-4:]]
                    raise CommandError(
                        f"runaway scheduling: more than {_MAX_DEFERRED} schedule/cancel requests "
                        f"made from inside commands in one step (latest: {', '.join(recent)}); "
                        "commands keep scheduling or cancelling each other"
                    )
                op, command, other = pending.popleft()
                self._depth += 1
                try:
                    if op is _SCHEDULE:
                        if self._shut_down:
                            continue
                        self._require_not_composed(command, "scheduled on its own")
                        self._schedule_now(command, None)
                    else:
                        self._cancel_now(command, other)
                finally:
                    self._depth -= 1
            failed = False
        finally:
            if failed:
                pending.clear()

    def _schedule_now(self, command: Command, _unused: Command | None) -> None:
        if command in self._scheduled:
            return
        if not self._enabled and not command.runs_when_disabled():
            return
        requirements = tuple(command.get_requirements())
        holders: dict[Command, None] = {}
        for subsystem in requirements:
            holder = self._requirements.get(subsystem)
            if holder is not None:
                if holder.get_interruption_behavior() is InterruptionBehavior.CANCEL_INCOMING:
                    return
                holders[holder] = None
        for holder in holders:
            self._end(holder, True, command)
        self._scheduled[command] = requirements
        self._scheduled_tuple = tuple(self._scheduled)
        for subsystem in requirements:
            self._requirements[subsystem] = command
        command.initialize()
        for hook in self._init_hooks:
            hook(command)

    def _cancel_now(self, command: Command, interruptor: Command | None) -> None:
        if command in self._scheduled:
            self._end(command, True, interruptor)

    def _end(self, command: Command, interrupted: bool, interruptor: Command | None) -> None:
        """End a scheduled command: ``end()``, hooks, then release it and its subsystems."""
        try:
            command.end(interrupted)
            if interrupted:
                for hook, with_interruptor in self._interrupt_hooks:
                    if with_interruptor:
                        hook(command, interruptor)
                    else:
                        hook(command)
            else:
                for hook in self._finish_hooks:
                    hook(command)
        finally:
            for subsystem in self._scheduled.pop(command, ()):
                if self._requirements.get(subsystem) is command:
                    del self._requirements[subsystem]
            self._scheduled_tuple = tuple(self._scheduled)

    # ---------------------------------------------------------------------------- subsystems

    def register_subsystem(self, *subsystems: Subsystem) -> None:
        """Register subsystems so their ``periodic()`` runs; re-registering changes nothing."""
        for subsystem in subsystems:
            if not isinstance(subsystem, Subsystem):
                raise CommandInputError(
                    f"register_subsystem: expected a Subsystem, got {subsystem!r}"
                )
            if type(subsystem).__hash__ is None:
                raise CommandInputError(_unhashable(subsystem))
        for subsystem in subsystems:
            self._subsystems.setdefault(subsystem, None)
        self._subsystems_changed()

    def unregister_subsystem(self, *subsystems: Subsystem) -> None:
        """Stop calling ``periodic()`` on these subsystems and forget their default commands."""
        for subsystem in subsystems:
            self._subsystems.pop(subsystem, None)
        self._subsystems_changed()

    def unregister_all_subsystems(self) -> None:
        """``unregister_subsystem`` for every registered subsystem (as commands2's
        ``unregisterAllSubsystems``): no ``periodic()`` and no default commands from now on.
        Running commands keep running and keep their requirements."""
        self._subsystems.clear()
        self._subsystems_changed()

    def get_subsystems(self) -> tuple[Subsystem, ...]:
        """The registered subsystems, in registration order."""
        return self._subsystem_tuple

    def _subsystems_changed(self) -> None:
        """Take the new state of ``_subsystems`` for the loop (after every change to it)."""
        self._subsystem_tuple = tuple(self._subsystems)
        self._defaults = tuple(
            (subsystem, default)
            for subsystem, default in self._subsystems.items()
            if default is not None
        )

    def set_default_command(self, subsystem: Subsystem, command: Command) -> None:
        """Run ``command`` whenever ``subsystem`` is idle; ``command`` must require it.

        Any command (including a decorated or grouped one) that requires the subsystem and is not
        itself part of a composition is accepted. A previous default command that is running is
        cancelled. Registers ``subsystem`` if needed.
        """
        if not isinstance(subsystem, Subsystem):
            raise CommandInputError(f"set_default_command: expected a Subsystem, got {subsystem!r}")
        self._check_command(command, "set_default_command")
        self._require_not_composed(command, f"the default command of {subsystem.get_name()!r}")
        if subsystem not in command.get_requirements():
            raise IllegalCommandUse(
                f"Default command {label(command)} must require its subsystem "
                f"{subsystem.get_name()!r}",
                command=command,
                subsystem=subsystem,
            )
        if command.get_interruption_behavior() is InterruptionBehavior.CANCEL_INCOMING:
            warnings.warn(
                f"Default command {command.get_name()!r} of {subsystem.get_name()!r} is "
                "CANCEL_INCOMING: no other command will be able to use the subsystem",
                stacklevel=2,
            )
        previous = self._subsystems.get(subsystem)
        self._subsystems[subsystem] = command
        self._subsystems_changed()
        if previous is not None and previous is not command:
            self.cancel(previous)

    def get_default_command(self, subsystem: Subsystem) -> Command | None:
        """The default command of ``subsystem``, or None."""
        return self._subsystems.get(subsystem)

    def remove_default_command(self, subsystem: Subsystem) -> None:
        """Remove the default command of ``subsystem``, cancelling it if it is running."""
        previous = self._subsystems.get(subsystem)
        if subsystem in self._subsystems:
            self._subsystems[subsystem] = None
            self._subsystems_changed()
        if previous is not None:
            self.cancel(previous)

    # ---------------------------------------------------------------------------- composition

    def register_composed_commands(self, *commands: Command) -> None:
        """Mark ``commands`` as members of a composition (called by groups and wrappers).

        Raises ``IllegalCommandUse`` if one is given twice, already composed, or scheduled.
        """
        seen: set[Command] = set()
        for command in commands:
            self._check_command(command, "register_composed_commands")
            if command in seen:
                raise IllegalCommandUse(
                    f"Command {label(command)} appears twice in one composition",
                    command=command,
                )
            seen.add(command)
            self._require_not_composed(command, "added to another composition")
            if command in self._scheduled:
                raise IllegalCommandUse(
                    f"Command {label(command)} is scheduled; a scheduled command cannot be "
                    "added to a composition",
                    command=command,
                )
        self._composed.update(commands)

    def is_composed(self, command: Command) -> bool:
        """True if ``command`` belongs to a group or decorator."""
        return command in self._composed

    def remove_composed_command(self, command: Command) -> None:
        """Free ``command`` from its composition so it may be scheduled or composed again.

        Use with care (as in commands2): the composition still holds and runs it.
        """
        self._check_command(command, "remove_composed_command")
        self._composed.discard(command)

    def clear_composed_commands(self) -> None:
        """Free every composed command (see ``remove_composed_command``)."""
        self._composed.clear()

    def _require_not_composed(self, command: Command, use: str) -> None:
        if command in self._composed:
            raise IllegalCommandUse(
                f"Command {label(command)} is part of a composition (a group or decorator) "
                f"and cannot be {use}; schedule the composition, or use as_proxy()",
                command=command,
            )

    # ---------------------------------------------------------------------------- triggers

    def get_default_button_loop(self) -> EventLoop:
        """The event loop that triggers bind to unless given another."""
        return self._default_loop

    def get_active_button_loop(self) -> EventLoop:
        """The event loop that ``run()`` polls."""
        return self._active_loop

    def set_active_button_loop(self, loop: EventLoop) -> None:
        """Poll ``loop`` instead of the current one from the next ``run()``."""
        if not isinstance(loop, EventLoop):
            raise CommandInputError(f"set_active_button_loop: expected an EventLoop, got {loop!r}")
        self._active_loop = loop

    def clear_buttons(self) -> None:
        """Forget every binding on the active event loop."""
        self._active_loop.clear()

    # ---------------------------------------------------------------------------- run record

    def add_log_source(self, source: LogSource) -> None:
        """Record ``source`` for the rest of this scheduler's life (the opmode): the runner logs
        its ``log_values()`` every loop and draws its ``plot_items()`` in the run's plot. Adding
        it again changes nothing (a command adds itself when it initializes)."""
        if not isinstance(source, LogSource):
            raise CommandInputError(
                f"add_log_source: expected an object with log_values() and plot_items(), "
                f"got {source!r}"
            )
        self._log_sources.setdefault(source, None)
        self._log_source_tuple = tuple(self._log_sources)

    def get_log_sources(self) -> tuple[LogSource, ...]:
        """The log sources, in the order added."""
        return self._log_source_tuple

    # -------------------------------------------------------------------------------- hooks

    def on_command_initialize(self, action: CommandHook) -> None:
        """Call ``action(command)`` after each command's ``initialize()``."""
        self._init_hooks.append(self._check_hook(action))

    def on_command_execute(self, action: CommandHook) -> None:
        """Call ``action(command)`` after each command's ``execute()``."""
        self._execute_hooks.append(self._check_hook(action))

    def on_command_finish(self, action: CommandHook) -> None:
        """Call ``action(command)`` after a command's ``end(False)`` (it finished normally)."""
        self._finish_hooks.append(self._check_hook(action))

    def on_command_interrupt(self, action: InterruptHook) -> None:
        """Call ``action(command)`` after a command's ``end(True)``.

        If ``action`` accepts two arguments it is called as ``action(command, interruptor)``,
        where ``interruptor`` is the command whose scheduling caused the interrupt, or None.
        """
        self._check_hook(action)
        self._interrupt_hooks.append((action, accepts(action, 2)))

    @staticmethod
    def _check_hook(action: Callable[..., object]) -> Callable[..., object]:
        if not callable(action):
            raise CommandInputError(f"scheduler hook: expected a callable, got {action!r}")
        return action

    def __repr__(self) -> str:
        return (
            f"<CommandScheduler {len(self._scheduled)} scheduled, "
            f"{len(self._subsystems)} subsystems, {'enabled' if self._enabled else 'disabled'}>"
        )
