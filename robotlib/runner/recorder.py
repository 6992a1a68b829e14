"""``LoopRecorder``: one row of the run log per loop, handed to whoever keeps or watches it.

A row holds, in this order: ``time`` (s on the run's clock), ``phase`` (init, run, end),
``loop_us`` (the loop's wall time), the backend's ``log_values()`` (a simulator's true pose), each
motor's commanded shaft velocity (``motor.<name>``, rad/s) and the velocity its encoder
measured (``velocity.<name>``, rad/s, at the output shaft), each encoder's count
(``encoder.<name>``: ``Encoder.ticks``, a dead wheel's, as user code reads it), every subsystem's
and log source's ``log_values()`` (the estimated pose, commanded speeds), the gamepads' inputs
(``gamepad1.<input>``: sticks and triggers as the opmode read them, buttons 1 or 0) from the
first loop a gamepad is away from rest, the opmode's ``Tunable`` values (``tune.<name>``, as the
loop used them), the markers the opmode set in the loop (``marker``: their names, ``OpMode.mark``)
and the telemetry frame last sent (``telemetry.<caption>``).

Each row goes to the in-memory ``RunLog`` (if the run keeps one), to ``log.csv`` (if it writes
one) and to every *observer*: a callable the loop hands the row to, such as a live view. The loop
never waits on an observer: one must return at once (queue the row and deal with it elsewhere). An
observer that raises is dropped from the run, and the run's notes say so; the robot keeps
driving. Observers must not change the row.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import fields
from math import floor as _floor
from typing import TYPE_CHECKING, Any

from robotlib.command import CommandScheduler, Subsystem
from robotlib.command.scheduler import LogSource
from robotlib.hardware.devices import Encoder, Motor
from robotlib.opmode.gamepad import Gamepad
from robotlib.opmode.opmode import MARKER_COLUMN
from robotlib.opmode.tunable import tunables
from robotlib.property_reader import keyed_reader
from robotlib.runlog import RunLog, RunLogWriter
from robotlib.runner.result import error_text

if TYPE_CHECKING:
    from robotlib.clock import Clock
    from robotlib.hardware.backend import Backend
    from robotlib.opmode.opmode import OpMode
    from robotlib.opmode.telemetry import Telemetry

#: Something the loop hands each row of the run log to (a live view); it must return at once.
LoopObserver = Callable[[Mapping[str, Any]], None]

#: Units of the columns the runner itself writes (others come from their sources' ``log_units``).
RUNNER_UNITS: Mapping[str, str] = {"time": "s", "phase": "", "loop_us": "us"}
#: Unit of each ``motor.<name>`` column: ``Motor.commanded_velocity``, the commanded shaft speed.
MOTOR_UNIT = "rad/s"
#: Units of the measured columns: a motor's shaft velocity (``velocity.<name>``), an encoder's
#: count (``encoder.<name>``; whole ticks, which also cost the log a fifth of a float's text).
VELOCITY_UNIT, ENCODER_UNIT = "rad/s", "ticks"
#: A gamepad's inputs, in ``Gamepad``'s order.
_INPUTS = tuple(f.name for f in fields(Gamepad))


class LoopRecorder:
    """Builds each loop's row (see the module docstring) and hands it on.

    ``opmode`` is the one running (its tunable values and markers are logged), ``gamepads``
    its ``gamepad1``, ``gamepad2``; ``log`` is the in-memory log to append to, ``writer`` the
    ``log.csv`` stream (either may be None); ``notes`` is where a dropped observer is reported
    (the run's notes).
    """

    def __init__(
        self,
        clock: Clock,
        telemetry: Telemetry,
        *,
        opmode: OpMode | None = None,
        gamepads: Sequence[Gamepad] = (),
        log: RunLog | None = None,
        writer: RunLogWriter | None = None,
        observers: Iterable[LoopObserver] = (),
        notes: list[str],
    ) -> None:
        self.clock = clock
        self.telemetry = telemetry
        self.log = log
        self.writer = writer
        self.observers = list(observers)
        self.notes = notes
        self.opmode = opmode
        #: (log column, attribute, unit) of each of the opmode's tunable values.
        self._tune_columns = [
            ("tune." + name, name, tunable.unit)
            for name, tunable in (tunables(type(opmode)) if opmode is not None else {}).items()
        ]
        self.backend: Backend | None = None
        #: The backend's values for every row from now on, once it is closed (``closed``).
        self._final_values: Mapping[str, Any] | None = None
        #: The last row recorded (empty before the first).
        self.last_row: dict[str, Any] = {}
        #: (log column, motor) for each motor, named once rather than every loop.
        self._motor_columns: list[tuple[str, Motor]] = []
        #: The measured velocity column of each motor.
        self._velocity_columns: list[str] = []
        #: Each motor's ``velocity`` by its column, read in one call.
        self._velocities: Callable[[], dict[str, float]] = dict
        #: Each encoder's ``ticks`` by its column, read in one call.
        self._encoder_columns: list[str] = []
        self._ticks: Callable[[], dict[str, int]] = dict
        #: (number, gamepad) of each gamepad not used yet (at rest since the start).
        self._idle_gamepads = tuple(enumerate(gamepads, 1))
        #: (number, gamepad, its columns) of each gamepad in use, by number.
        self._used_gamepads: list[tuple[int, Gamepad, tuple[tuple[str, str], ...]]] = []
        #: The run's subsystems and log sources, kept by ``keep_sources`` at the end.
        self._kept: tuple[tuple[Subsystem, ...], tuple[LogSource, ...]] | None = None

    def attach(self, backend: Backend) -> None:
        """Record ``backend``'s values and its motors' commands from now on."""
        self.backend = backend
        motors = backend.hardware_map.devices(Motor)
        self._motor_columns = [("motor." + motor.name, motor) for motor in motors]
        velocity_motors = {"velocity." + motor.name: motor for motor in motors}
        self._velocity_columns = list(velocity_motors)
        self._velocities = keyed_reader(velocity_motors, "velocity")  # one call in the simulator
        encoders = {"encoder." + e.name: e for e in backend.hardware_map.devices(Encoder)}
        self._encoder_columns = list(encoders)
        self._ticks = keyed_reader(encoders, "ticks")  # one call in the simulator

    def closed(self, values: Mapping[str, Any]) -> None:
        """The backend is closed: rows from now on have ``values`` (its last ``log_values()``,
        or none when they could not be had) instead of asking it again."""
        self._final_values = values

    def keep_sources(self) -> None:
        """Take the scheduler's subsystems and log sources now and use those for the rows and
        units from now on (the end of a run resets the scheduler before its last row)."""
        scheduler = CommandScheduler.get_instance()
        self._kept = (scheduler.get_subsystems(), scheduler.get_log_sources())

    @property
    def kept_sources(self) -> tuple[LogSource, ...]:
        """The log sources ``keep_sources`` took (none before), for the plot's items."""
        return () if self._kept is None else self._kept[1]

    def record(self, phase: str, loop_time: float | None) -> None:
        """Record this loop's row; ``loop_time`` is its wall time in seconds (None for a row
        that is not a loop).

        :raises OutputError: ``log.csv`` cannot be written.
        """
        # round(t, 9) and round(us, 1) as a floor: ndigits rounding formats the number as text
        # and reads it back, which costs more than the rest of the row (times are >= 0)
        row: dict[str, Any] = {
            "time": _floor(self.clock.now() * 1e9 + 0.5) / 1e9,
            "phase": phase,
            "loop_us": None if loop_time is None else _floor(loop_time * 1e7 + 0.5) / 10.0,
        }
        # ``row |= values`` is ``row.update(values)`` without the cost of a method call
        if self._final_values is not None:
            row |= self._final_values
        elif self.backend is not None:
            row |= self.backend.log_values()
        for column, motor in self._motor_columns:
            row[column] = motor.commanded_velocity
        row |= self._velocities()
        row |= self._ticks()
        if self._kept is None:  # the scheduler's own tuples: no getter calls, every loop
            scheduler = CommandScheduler.get_instance()
            subsystems, sources = scheduler._subsystem_tuple, scheduler._log_source_tuple
        else:
            subsystems, sources = self._kept
        for subsystem in subsystems:
            row |= subsystem.log_values()
        for source in sources:
            row |= source.log_values()
        for idle in self._idle_gamepads:
            if not idle[1].is_idle():
                self._use_gamepad(idle)
        for _, pad, columns in self._used_gamepads:
            for column, name in columns:
                value = getattr(pad, name)
                row[column] = int(value) if value is True or value is False else value
        opmode = self.opmode
        if opmode is not None:
            for column, name, _ in self._tune_columns:
                row[column] = getattr(opmode, name)
            if opmode._markers:  # only then a new list for the next loop's (take_markers)
                row[MARKER_COLUMN] = " ".join(opmode.take_markers())
        data = self.telemetry.data
        if data:
            for caption, value in data.items():
                row["telemetry." + caption] = value
        self.last_row = row
        if self.log is not None:
            self.log.record(row)
        if self.writer is not None:
            self.writer.write(row)
        if self.observers:
            self._hand_on(row)

    def _use_gamepad(self, idle: tuple[int, Gamepad]) -> None:
        """Log gamepad ``idle`` (number, gamepad) from this row on: it is away from rest."""
        number, pad = idle
        prefix = f"gamepad{number}."
        columns = tuple((prefix + name, name) for name in _INPUTS)
        self._used_gamepads.append((number, pad, columns))
        self._used_gamepads.sort(key=_number)  # gamepad1's columns first, whichever came first
        # a new tuple: the row being recorded may still be going through the old one
        self._idle_gamepads = tuple(other for other in self._idle_gamepads if other is not idle)

    def _hand_on(self, row: Mapping[str, Any]) -> None:
        for observer in list(self.observers):
            try:
                observer(row)
            except Exception as error:  # a broken view must not stop the robot
                self.observers.remove(observer)
                self.notes.append(
                    f"observer {_name(observer)} dropped at t={row['time']:.3f} s: "
                    f"{error_text(error)}"
                )

    def units(self, columns: Iterable[str]) -> dict[str, str | None]:
        """Each column's unit: the runner's own, and the ``log_units()`` of the backend, the
        subsystems and the log sources that have one (None where nobody says)."""
        units: dict[str, str] = dict(RUNNER_UNITS)
        if self.backend is not None:
            units.update(self.backend.log_units())
        for column, _ in self._motor_columns:
            units[column] = MOTOR_UNIT
        for column in self._velocity_columns:
            units[column] = VELOCITY_UNIT
        for column in self._encoder_columns:
            units[column] = ENCODER_UNIT
        units[MARKER_COLUMN] = ""
        for _, _, pad_columns in self._used_gamepads:
            units.update((column, "") for column, _ in pad_columns)
        for column, _, unit in self._tune_columns:
            units[column] = unit
        scheduler = CommandScheduler.get_instance()
        kept = self._kept or ((), ())
        for source in (
            *kept[0],
            *kept[1],
            *scheduler.get_subsystems(),
            *scheduler.get_log_sources(),
        ):
            log_units = getattr(source, "log_units", None)  # optional for a log source
            if log_units is not None:
                units.update(log_units())
        return {
            column: units.get(column, "" if column.startswith("telemetry.") else None)
            for column in columns
        }


def _number(used: tuple[int, Gamepad, tuple[tuple[str, str], ...]]) -> int:
    return used[0]


def _name(observer: LoopObserver) -> str:
    return getattr(observer, "__qualname__", None) or type(observer).__name__
