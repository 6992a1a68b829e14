"""Runner: time limits, error paths, safety on the way out, the run log."""

from __future__ import annotations

import time

import pytest
from fake_backend import FakeBackend, fake_config

from robotlib.hardware import Motor, register_backend
from robotlib.opmode import OpMode
from robotlib.runlog import read_csv
from robotlib.runner import ERROR, INTERRUPTED, TIME_LIMIT, Runner

pytestmark = pytest.mark.usefixtures("fake_backend")


class Drives(OpMode):
    """Sets both motors to full power every loop and reports a number."""

    time_limit = 0.1

    def init(self):
        self.left = self.hardware_map.get(Motor, "left")
        self.right = self.hardware_map.get(Motor, "right")

    def loop(self):
        self.left.set_power(1.0)
        self.right.set_power(1.0)
        self.telemetry.add_data("speed", 1.5)
        self.telemetry.update()


def run(opmode, **options):
    options.setdefault("telemetry_stream", None)
    return Runner(opmode, fake_config(), **options).run()


def test_time_limit_counts_from_start_and_motors_end_stopped(tmp_path):
    result = run(Drives(), init_time=0.05, run_dir=tmp_path)
    assert result.reason == TIME_LIMIT
    assert result.sim_time == pytest.approx(0.15, abs=1e-9)
    backend = FakeBackend.instances[0]
    assert backend.closed
    assert backend.motor_commands_at_close == {"left": 0.0, "right": 0.0}


class Crashes(Drives):
    """Raises in one chosen phase."""

    def __init__(self, phase):
        super().__init__()
        self.phase = phase
        self.stopped = False

    def fail_if(self, name):
        if name == self.phase:
            raise RuntimeError(f"failed in {name}")

    def init(self):
        super().init()
        self.fail_if("init")

    def start(self):
        self.fail_if("start")

    def loop(self):
        super().loop()
        self.fail_if("loop")

    def stop(self):
        self.stopped = True
        self.fail_if("stop")


@pytest.mark.parametrize("phase", ["init", "start", "loop", "stop"])
def test_exception_in_any_phase_ends_cleanly(phase, tmp_path):
    opmode = Crashes(phase)
    result = run(opmode, run_dir=tmp_path)
    assert result.reason == ERROR
    assert result.exit_code == 1
    assert result.error_phase == phase
    assert f"failed in {phase}" in result.traceback
    assert f"failed in {phase}" in result.summary()
    assert opmode.stopped  # the stop phase ran
    assert FakeBackend.instances[0].closed
    assert FakeBackend.instances[0].motor_commands_at_close == {"left": 0.0, "right": 0.0}
    assert (tmp_path / "log.csv").exists()  # the log was flushed


def test_keyboard_interrupt_stops_cleanly():
    class CtrlC(Drives):
        def loop(self):
            super().loop()
            if self.time_since_start > 0.02:
                raise KeyboardInterrupt

        def stop(self):
            self.stopped = True

    opmode = CtrlC()
    result = run(opmode)
    assert result.reason == INTERRUPTED
    assert result.exit_code == 130
    assert opmode.stopped
    assert FakeBackend.instances[0].closed


def test_run_log_has_time_backend_values_and_telemetry(tmp_path):
    result = run(Drives(), run_dir=tmp_path)
    log = read_csv(result.log_path)
    assert log.has_columns("time", "loop_us", "true_x", "telemetry.speed", "motor.left")
    *loops, end = log.rows
    times = [row["time"] for row in loops]
    assert times[0] == 0.0
    assert times[-1] == 0.11  # start at 0.01, then 0.1 s, written without float noise
    assert all(b - a == pytest.approx(0.01) for a, b in zip(times, times[1:], strict=False))
    assert loops[-1]["telemetry.speed"] == 1.5 and loops[-1]["motor.left"] == 20.0
    # after the loops, one row with the motors stopped
    assert end["phase"] == "end" and end["time"] == 0.11 and end["loop_us"] is None
    assert end["motor.left"] == end["motor.right"] == 0.0
    assert result.final_true_pose is not None


def test_realtime_flag_paces_a_simulated_run():
    result = run(Drives(), realtime=True, time_limit=0.2)
    assert result.wall_time >= 0.18


class WallClockBackend(FakeBackend):
    """Like the fake backend, but 'hardware': the runner uses the monotonic clock."""

    simulated = False


def test_on_the_wall_clock_the_period_is_kept_and_overruns_counted():
    register_backend("fake-hw", WallClockBackend)

    class SlowEveryFifthLoop(OpMode):
        time_limit = 0.3

        def loop(self):
            if self.loops % 5 == 4:
                time.sleep(0.025)  # two and a half periods: the next deadline is missed
            self.loops += 1

    opmode = SlowEveryFifthLoop()
    opmode.loops = 0
    result = run(opmode, backend="fake-hw")
    assert result.reason == TIME_LIMIT
    assert 0.3 <= result.sim_time < 0.6  # paced to the wall clock, not run flat out
    # each slow loop ends past the next loop's start: an overrun (the run may end after the last
    # one before it is counted); a loaded machine adds overruns, never takes one away
    slow = (opmode.loops + 1) // 5
    assert slow >= 3
    assert result.overruns >= slow - 1
    # The loops after a slow one start on a new 10 ms grid, they do not burst to catch up: a
    # cycle of five loops takes 4 x 10 + 25 ms, about 12.5 ms a loop over the run with init and
    # start, where a runner catching up on the old grid averages 10 ms and one not paced far
    # less. Late wake-ups on a loaded machine only make loops later, so the mean longer.
    starts = [t for kind, t in FakeBackend.events if kind == "read"]
    mean_period = (starts[-1] - starts[0]) / (len(starts) - 1)
    assert mean_period > 0.011


def _terminal(text: str) -> list[str]:
    """The lines a terminal shows for ``text``: ``\\r`` goes back to the line's start, later
    characters overwrite earlier ones."""
    lines, line, column = [], [], 0
    for char in text:
        if char == "\r":
            column = 0
        elif char == "\n":
            lines.append("".join(line).rstrip())
            line, column = [], 0
        else:
            line[column : column + 1] = [char]
            column += 1
    if "".join(line).strip():
        lines.append("".join(line).rstrip())
    return lines


@pytest.mark.parametrize("backend", ["fake", "fake-hw"])
def test_the_progress_line_never_shares_a_line_with_telemetry(backend, monkeypatch):
    """Progress (stderr) and telemetry (stdout) on one terminal: each telemetry line is clean,
    and the progress is gone at the end; on a wall-clock backend it does not say simulated."""
    import io

    import robotlib.runner.progress

    register_backend("fake-hw", WallClockBackend)
    monkeypatch.setattr(robotlib.runner.progress, "PROGRESS_INTERVAL", 0.0)  # at every 256th loop

    class Reports(OpMode):
        time_limit = 0.6 if backend == "fake" else 1.2  # 300 or 600 loops: 256 make a progress

        def loop(self):
            self.telemetry.add_data("t", self.time_since_start)

    screen = io.StringIO()
    result = run(Reports(), backend=backend, period=0.002, telemetry_stream=screen,
                 progress_stream=screen, telemetry_interval=0.1)  # fmt: skip
    assert result.reason == TIME_LIMIT
    assert (
        "s simulated" in screen.getvalue()
        if backend == "fake"
        else "simulated" not in (screen.getvalue())
    )
    assert " s" in screen.getvalue().split("\r")[1]  # a progress line was shown
    lines = _terminal(screen.getvalue())
    assert lines and all(line.startswith("[") for line in lines), lines


def test_inputs_reach_the_gamepads_before_the_opmode_runs_and_observers_see_every_row():
    """What a live view plugs in: its gamepad as an input, its page as an observer."""

    class BrowserGamepad:
        def apply(self, now, gamepad1, gamepad2):
            gamepad1.a = now >= 0.05

    class PressesA(OpMode):
        time_limit = 0.1

        def loop(self):
            self.telemetry.add_data("a", self.gamepad1.a)
            self.telemetry.update()

    rows = []
    result = run(PressesA(), inputs=[BrowserGamepad()], observers=[rows.append])
    assert result.reason == TIME_LIMIT
    assert rows == result.log.rows  # every row, the end row too, as recorded
    pressed = {row["time"]: row.get("telemetry.a") for row in rows if row["phase"] == "run"}
    assert pressed[0.04] is False and pressed[0.05] is True  # seen in the loop it was applied


def test_a_failing_observer_is_dropped_with_a_note_and_the_run_goes_on():
    def view(row):
        if row["time"] >= 0.03:
            raise OSError("socket closed")

    result = run(Drives(), observers=[view])
    assert result.reason == TIME_LIMIT and result.error is None
    assert any("dropped at t=0.030 s: OSError: socket closed" in n for n in result.notes)
