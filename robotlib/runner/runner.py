"""``Runner``: the fixed-rate loop that runs an opmode on a backend.

One loop: the clock advances one period (``LoopPacer``) -> the backend reads its sensors -> the
loop's inputs are applied (a gamepad script) -> every subsystem's ``periodic()`` runs
(``CommandScheduler.run_subsystems()``: a pose from ``create_odometry`` is current in every
opmode kind) -> the opmode runs (for a ``CommandOpMode``: the rest of the scheduler's run) -> the
backend writes its actuators -> a row of the run log is recorded and handed on (``LoopRecorder``:
to the in-memory log, ``log.csv``, observers such as a live view).

On a simulated backend the clock is a ``SimClock`` advanced by exactly one period per loop, as
fast as the CPU allows (or paced to the wall clock with ``realtime=True``, ``speed`` times as
fast). On hardware it is the monotonic clock: the loop keeps its period and counts overruns.

A driver station (``robotlib.driver_station``: the live view's) starts the run as an FTC Driver
Station does: the run waits for its INIT before ``init()`` and runs ``init_loop()`` until its
START; it is also one of the loop's inputs (gamepads, tunable values, STOP) and observers.

The end of a run is one path, whatever ends it (``robotlib.runner.ending``): the opmode's stop
phase once, then every command ended; with stop signals held, every motor at zero and the backend
closed, waited for within a bound (``robotlib.runner.closing``); a last log row (phase ``end``:
the motors stopped); the log closed, ``run.json`` written and the plot drawn
(``robotlib.runner.run_folder``; a plot that fails is a note, not an error). The first error is
the run's error; later ones are kept only as notes.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterable, Mapping
from contextlib import suppress
from pathlib import Path
from time import perf_counter
from typing import Any, Protocol, TextIO

from robotlib.clock import MonotonicClock, SimClock
from robotlib.command import CommandScheduler
from robotlib.config import MAX_LOOP_PERIOD, MIN_LOOP_PERIOD, RobotConfig
from robotlib.driver_station import DriverStation
from robotlib.errors import InputError, OutputError
from robotlib.gamepad_script import GamepadScript
from robotlib.hardware.backend import Backend, get_backend
from robotlib.hardware.hardware_map import HardwareMap
from robotlib.opmode.gamepad import Gamepad
from robotlib.opmode.opmode import OpMode, check_attributes
from robotlib.opmode.telemetry import DEFAULT_INTERVAL, Telemetry
from robotlib.plot_items import PlannedPath
from robotlib.runlog import RunLog
from robotlib.runner.ending import RunEnding, RunStopped
from robotlib.runner.pacing import LoopPacer
from robotlib.runner.progress import ProgressLine
from robotlib.runner.recorder import LoopObserver, LoopRecorder
from robotlib.runner.result import FINISHED, TIME_LIMIT, RunResult, error_text, pose_from_row
from robotlib.runner.run_folder import RunFolder, check_plot_format, source_file, versions
from robotlib.stop_signals import StopSignals
from robotlib.validation import non_negative, positive

#: Run until the opmode's own ``time_limit``.
OPMODE_DEFAULT: Any = object()


class LoopInput(Protocol):
    """Something that feeds the loop from outside, at the start of each loop once the sensors
    are read (a gamepad script; a live view's gamepads or tuned values). ``apply`` must return
    at once: the loop never waits on an input. It may end the run here by raising
    ``RunStopped`` (a driver station's STOP or emergency stop)."""

    def apply(self, now: float, gamepad1: Gamepad, gamepad2: Gamepad) -> None: ...


def check_loop_period(period: float) -> float:
    """``period`` (s) as a float if it is a loop period robotlib runs, else ``InputError``.

    The same range as the config's ``loop_period``: 1e-4 s to 1 s.
    """
    if (
        isinstance(period, bool)
        or not isinstance(period, int | float)
        or not (MIN_LOOP_PERIOD <= period <= MAX_LOOP_PERIOD)
    ):
        raise InputError(
            f"loop period must be between {MIN_LOOP_PERIOD:g} s and {MAX_LOOP_PERIOD:g} s, "
            f"got {period!r}"
        )
    return float(period)


class Runner:
    """Runs one opmode on one backend; build it, then call ``run()`` once.

    ``backend`` names the backend (default: the config's); ``backend_options`` are passed to its
    constructor (e.g. ``{"settings": sim.settings.preset_settings("realistic", config)}``).
    ``period`` (s, 1e-4 to 1) defaults to the config's loop period; ``time_limit`` (s after
    start) to the opmode's; ``init_time`` (s) is how long init lasts before start.
    ``setup(backend)`` runs once the backend exists, before ``init()`` (e.g. to script simulator
    disturbances). With a ``run_dir`` the log is streamed to ``log.csv`` there as the run goes,
    and ``run.json`` (what ran, how it ended, each column's unit) and the backend's plot
    (``plot.png``, or ``plot.svg`` with ``plot_format="svg"``) are written at the end.
    ``keep_log`` keeps the rows in memory too (and each loop's times in ``loop_times``); by
    default only a run without a ``run_dir`` keeps them, so a long run on a robot uses flat
    memory (``RunResult.log`` then reads the file back).

    A ``gamepad_script`` (``robotlib.gamepad_script``), then each of ``inputs``, is applied to
    ``gamepad1`` / ``gamepad2`` at the start of each loop; each of ``observers`` is handed every
    row of the run log as it is recorded (``robotlib.runner.recorder``). Neither is waited on.
    An observer with a ``begin(runner)`` method is told when the run is about to start
    (backend built, before ``init()``; ``what_ran()`` and ``units()`` answer then), one with
    ``end(result)`` how it ended (after ``run.json`` is written). A ``station``
    (``robotlib.driver_station.DriverStation``) is an input and an observer that also starts the
    run: INIT and START come from it, not ``init_time``. ``speed`` scales ``realtime`` pacing
    (0.5: half as fast as the wall clock).

    :raises InputError: a bad period, time limit, init time or plot format (when built).
    """

    def __init__(
        self,
        opmode: OpMode,
        config: RobotConfig,
        *,
        backend: str | None = None,
        backend_options: Mapping[str, Any] | None = None,
        period: float | None = None,
        time_limit: float | None = OPMODE_DEFAULT,
        init_time: float = 0.0,
        realtime: bool = False,
        telemetry_stream: TextIO | None = sys.stdout,
        telemetry_interval: float = DEFAULT_INTERVAL,
        progress_stream: TextIO | None = None,
        run_dir: str | Path | None = None,
        plot: bool = True,
        plot_format: str = "png",
        setup: Callable[[Backend], None] | None = None,
        keep_log: bool | None = None,
        gamepad_script: GamepadScript | None = None,
        inputs: Iterable[LoopInput] = (),
        observers: Iterable[LoopObserver] = (),
        station: DriverStation | None = None,
        speed: float = 1.0,
    ) -> None:
        self.opmode = opmode
        self.config = config
        self.backend_name = backend or config.backend
        self.backend_options = dict(backend_options or {})
        self.period = check_loop_period(period if period is not None else config.loop_period)
        check_attributes(opmode)
        self.time_limit = opmode.time_limit if time_limit is OPMODE_DEFAULT else time_limit
        if self.time_limit is not None:
            non_negative("time limit (s; None for none)", self.time_limit)
        self.init_time = non_negative("init time (s)", init_time)
        self.realtime = realtime
        self.speed = positive("speed (simulated s per wall s)", speed)
        self.telemetry_stream = telemetry_stream
        self.telemetry_interval = telemetry_interval
        self.progress_stream = progress_stream
        self.run_dir = Path(run_dir) if run_dir is not None else None
        self.plot = plot
        self.plot_format = check_plot_format(plot_format)
        self.setup = setup
        self.keep_log = self.run_dir is None if keep_log is None else keep_log
        self.gamepad_script = gamepad_script
        self.inputs: list[LoopInput] = [gamepad_script] if gamepad_script is not None else []
        self.inputs.extend(inputs)
        # a script counts some times from what the log shows (START, a path's end, a marker)
        self.observers: list[LoopObserver] = [] if gamepad_script is None else [gamepad_script]
        self.observers.extend(observers)
        self.station = station
        if station is not None:
            self.inputs.append(station)
            self.observers.append(station)
        self.gamepad1, self.gamepad2 = Gamepad(), Gamepad()
        self.backend: Backend | None = None

    def run(self) -> RunResult:
        """Run the opmode to its end and return how it went.

        Errors in user code, in the backend and in writing the log are reported in the result,
        never raised; the end path of the module docstring runs in every case.

        :raises BackendError: the backend cannot be found (nothing has run).
        :raises OpModeError: the opmode's ``__init__`` did not call ``super().__init__()``.
        A run folder is created once the backend is up: a backend that does not start (a CAN
        bus that does not open) leaves none. The run folder or its ``log.csv`` failing to be
        created ends the run as a log error, before init (the CLI checks ``--out`` first).
        """
        factory = get_backend(self.backend_name)
        simulated = bool(getattr(factory, "simulated", False))
        clock = self._clock = SimClock() if simulated else MonotonicClock()
        result = self._result = RunResult(self.opmode.name, FINISHED, period=self.period)
        if self.keep_log:
            result._log = RunLog()
        if self.gamepad_script is not None:
            self.gamepad_script.rewind()
        self._progress: ProgressLine | None = None
        telemetry_stream = self.telemetry_stream
        if self.progress_stream is not None:
            total = None if self.time_limit is None else self.init_time + self.time_limit
            self._progress = ProgressLine(
                self.progress_stream, clock, total=total, simulated=simulated
            )
            if telemetry_stream is not None:
                telemetry_stream = self._progress.clearing(telemetry_stream)
        telemetry = Telemetry(clock, interval=self.telemetry_interval, stream=telemetry_stream)
        self._telemetry = telemetry
        self._attach(HardwareMap())  # the opmode has all but its devices even if the backend fails
        CommandScheduler.get_instance().set_clock(clock)
        self.backend = None
        self._phase = "backend"
        self._started = False
        self._pacer = LoopPacer(clock, self.period, realtime=self.realtime, speed=self.speed)
        self._wall_start = time.perf_counter()
        self._recorder = LoopRecorder(
            clock,
            telemetry,
            opmode=self.opmode,
            gamepads=(self.gamepad1, self.gamepad2),
            log=result._log,
            observers=self.observers,
            notes=result.notes,
        )
        self._folder: RunFolder | None = None
        with StopSignals() as signals:
            self._ending = ending = RunEnding(result, signals)
            try:
                try:
                    self._run_phases(factory)
                except RunStopped as stop:
                    ending.stopped(stop, self.backend)
                except KeyboardInterrupt as interrupt:
                    ending.interrupted(interrupt)
                except OutputError as error:  # the log could not be written: end now
                    ending.failed(error, "log")
                except BaseException as error:  # user code may raise anything, even exit
                    ending.failed(error, self.opmode._phase_of_error(self._phase))
            except KeyboardInterrupt as interrupt:  # a second signal while noting the first
                ending.interrupted(interrupt)
            finally:
                signals.holding = True
                self._end()
        return result

    # -- the run -------------------------------------------------------------------------------
    def _attach(self, hardware_map: HardwareMap) -> None:
        self.opmode.attach(
            clock=self._clock,
            hardware_map=hardware_map,
            telemetry=self._telemetry,
            robot_config=self.config,
            gamepad1=self.gamepad1,
            gamepad2=self.gamepad2,
        )

    def _run_phases(self, factory: Callable[..., Backend]) -> None:
        clock, opmode = self._clock, self.opmode
        backend = self.backend = factory(self.config, clock, **self.backend_options)
        self._open_folder()  # only once the backend is up: a run that never started leaves none
        self._attach(backend.hardware_map)
        self._recorder.attach(backend)
        self._phase = "setup"
        if self.setup is not None:
            self.setup(backend)
        for observer in self.observers:
            begin = getattr(observer, "begin", None)
            if begin is not None:
                begin(self)
        station = self.station
        if station is not None:
            station.wait_for_init()
        self._pacer.restart()
        self._wall_start = time.perf_counter()
        self._phase = "init"
        self._tick(opmode.run_init, "init", advance=False)
        self._phase = "init_loop"
        # init loops until the station's START, or the tick at which start falls due (at the
        # earliest, the next one)
        while not opmode.finished and (
            not station.start_pressed()
            if station is not None
            else clock.now() + self.period < self.init_time - 1e-9
        ):
            self._tick(opmode.run_init_loop, "init")
        if opmode.finished:
            return
        self._phase = "start"
        self._started = True
        self._tick(opmode.run_start, "run")
        self._phase = "loop"
        end = float("inf") if self.time_limit is None else clock.now() + self.time_limit - 1e-9
        while not opmode.finished:
            if clock.now() >= end:
                self._result.reason = TIME_LIMIT
                return
            self._tick(opmode.run_loop, "run")

    def _open_folder(self) -> None:
        """Create the run folder (``log.csv`` started, ``run.json`` written) if there is one."""
        if self.run_dir is None:
            return
        folder = self._folder = RunFolder(
            self.run_dir,
            what_ran=self.what_ran,
            units=self._recorder.units,
            plot_format=self.plot_format,
        )
        self._recorder.writer = folder.writer
        self._result.log_path, self._result.info_path = folder.log_path, folder.info_path

    def _tick(self, step: Callable[[], None], phase: str, *, advance: bool = True) -> None:
        """One loop: wait for it, read, apply the inputs, run ``step``, write, record."""
        backend, result = self.backend, self._result
        assert backend is not None
        if advance:
            self._pacer.wait()
        began = perf_counter()
        backend.read()
        for source in self.inputs:
            source.apply(self._clock.now(), self.gamepad1, self.gamepad2)
        control_began = perf_counter()
        try:
            if advance:  # every loop after init(), which builds the robot: odometry current
                CommandScheduler.get_instance().run_subsystems()
            step()
        except BaseException:
            # the loop that faulted has its row too; a log failure resurfaces at close
            with suppress(Exception):
                self._recorder.record(phase, None)
            raise
        control_ended = perf_counter()
        backend.write()
        loop_time = perf_counter() - began
        if self.keep_log:
            result.loop_times.append(loop_time)
            result.control_times.append(control_ended - control_began)
        result.loops += 1
        self._recorder.record(phase, loop_time)
        if self._progress is not None and result.loops % 256 == 0:
            self._progress.show()

    # -- the end -------------------------------------------------------------------------------
    def _end(self) -> None:
        """The end path of the module docstring; runs once, with stop signals held."""
        result, ending, recorder = self._result, self._ending, self._recorder
        # the run's subsystems, for its last row and units (a CommandOpMode's stop resets the
        # scheduler)
        recorder.keep_sources()
        ending.stop_opmode(self.opmode)
        ending.stop_hardware(self.backend)
        recorder.closed(ending.last_values)
        try:
            recorder.record("end", None)
        except OutputError as error:
            ending.failed(error, "log")
        except Exception as error:
            ending.failed(error, "stop")
        CommandScheduler.reset_instance()
        result.overruns = self._pacer.overruns
        result.sim_time = round(self._clock.now(), 9)  # no float noise from the sum
        result.wall_time = time.perf_counter() - self._wall_start
        if self._progress is not None:
            self._progress.clear()
        result.final_true_pose = pose_from_row(recorder.last_row, "true")
        result.final_estimated_pose = pose_from_row(recorder.last_row, "est")
        if self._folder is not None:
            self._close_folder(self._folder)
        ending.note_held_signals()
        for observer in self.observers:
            end = getattr(observer, "end", None)
            if end is None:
                continue
            try:
                end(result)
            except Exception as error:  # a view that fails at the end, never the run
                result.notes.append(f"observer {type(observer).__name__}: {error_text(error)}")

    def _close_folder(self, folder: RunFolder) -> None:
        """Close ``log.csv``, draw the plot (or say why not), write the final ``run.json``."""
        result, ending = self._result, self._ending
        try:
            folder.writer.close()
        except OutputError as error:
            ending.failed(error, "log")
        if self.plot and self.backend is not None:
            if ending.close_hung:
                result.notes.append("plot skipped: the backend's close() hung")
            elif not self._started:
                phase = result.error_phase or "init"
                result.notes.append(f"plot skipped: the run ended in {phase} before start")
            else:
                result.plot_path, notes = folder.draw_plot(
                    self.backend,
                    result._log,
                    [
                        item
                        for source in self._recorder.kept_sources
                        for item in source.plot_items()
                    ],
                    self.opmode.plot_path,
                    opmode=self.opmode.name,
                    interruptible=self._ending.signals.interruptible,
                )
                result.notes.extend(notes)
        if result.plot_path is None:
            folder.remove_stale_plot()
        try:
            folder.write_info(end=result.end_info())
        except OutputError as error:
            ending.failed(error, "log")

    @property
    def overruns(self) -> int:
        """Loops that started late so far (during a run)."""
        return self._pacer.overruns

    def units(self, columns: Iterable[str]) -> dict[str, str | None]:
        """Each log column's unit, as ``run.json`` has them (during a run)."""
        return self._recorder.units(columns)

    def what_ran(self) -> dict[str, Any]:
        """The top of ``run.json``: what ran, on what, how it was set up; at the end, the paths
        the commands followed (each ``PlannedPath`` as JSON)."""
        return {
            "opmode": self.opmode.name,
            "opmode_file": source_file(type(self.opmode)),
            "robot": self.config.name,
            "robot_config": None if self.config.source is None else str(self.config.source),
            "backend": self.backend_name,
            **(dict(self.backend.run_info()) if self.backend is not None else {}),
            "period_s": self.period,
            "time_limit_s": self.time_limit,
            "init_time_s": self.init_time,
            "realtime": self.realtime,
            "speed": self.speed,
            "versions": versions(),
            "paths": [
                item.as_json()
                for source in self._recorder.kept_sources
                for item in source.plot_items()
                if isinstance(item, PlannedPath)
            ],
        }


def run_opmode(opmode: OpMode, config: RobotConfig, **options: Any) -> RunResult:
    """Run ``opmode`` on ``config``'s backend; ``options`` are those of ``Runner``."""
    return Runner(opmode, config, **options).run()
