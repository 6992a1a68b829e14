"""``LoopRecorder``: each loop's row, its units, and what it is handed to."""

from __future__ import annotations

from dataclasses import fields

import pytest
from fake_backend import fake_config

from robotlib.clock import SimClock
from robotlib.command import CommandScheduler, Subsystem
from robotlib.hardware import Encoder, Motor
from robotlib.opmode import Gamepad
from robotlib.opmode.telemetry import Telemetry
from robotlib.runlog import RunLog, RunLogWriter, read_csv
from robotlib.runner.recorder import LoopRecorder


class Lift(Subsystem):
    height = 0.25

    def log_values(self):
        return {"lift.height": self.height}

    def log_units(self):
        return {"lift.height": "m"}


class PathSource:
    """A log source (not a subsystem) as a command adds one."""

    def log_values(self):
        return {"path.progress": 0.5}

    def plot_items(self):
        return ["planned path"]


@pytest.fixture
def parts(fake_backend):
    clock = SimClock()
    backend = fake_backend(fake_config(), clock)
    telemetry = Telemetry(clock, stream=None)
    return clock, backend, telemetry


def test_a_row_has_time_phase_loop_time_backend_motors_measured_subsystems_sources_telemetry(
    parts,
):
    clock, backend, telemetry = parts
    Lift()
    CommandScheduler.get_instance().add_log_source(PathSource())
    log = RunLog()
    recorder = LoopRecorder(clock, telemetry, log=log, notes=[])
    recorder.attach(backend)
    left = backend.hardware_map.get(Motor, "left")
    left.set_velocity(3.0)
    backend.hardware_map.get(Encoder, "odo_left").count = 1000  # half a turn
    telemetry.add_data("mode", "auto")
    telemetry.update()
    clock.advance(0.01)
    recorder.record("run", 0.0012345)
    assert log.rows == [recorder.last_row]
    assert recorder.last_row == {
        "time": 0.01,
        "phase": "run",
        "loop_us": 1234.5,
        "true_x": 0.01,
        "true_y": 0.0,
        "true_heading": 0.0,
        "motor.left": 3.0,
        "motor.right": 0.0,
        "velocity.left": 3.0,  # measured: the fake motor turns at its command
        "velocity.right": 0.0,
        "encoder.odo_left": 1000,  # ticks
        "encoder.odo_right": 0,
        "lift.height": 0.25,
        "path.progress": 0.5,
        "telemetry.mode": "auto",
    }
    assert recorder.units(log.columns) == {
        "time": "s",
        "phase": "",
        "loop_us": "us",
        "true_x": None,  # the fake backend says no units
        "true_y": None,
        "true_heading": None,
        "motor.left": "rad/s",
        "motor.right": "rad/s",
        "velocity.left": "rad/s",
        "velocity.right": "rad/s",
        "encoder.odo_left": "ticks",
        "encoder.odo_right": "ticks",
        "lift.height": "m",
        "path.progress": None,
        "telemetry.mode": "",
    }


def test_a_gamepad_is_logged_from_the_first_loop_it_is_away_from_rest(parts):
    clock, backend, telemetry = parts
    one, two = Gamepad(), Gamepad()
    recorder = LoopRecorder(clock, telemetry, gamepads=(one, two), notes=[])
    recorder.attach(backend)
    recorder.record("init", 0.001)
    assert not any(column.startswith("gamepad") for column in recorder.last_row)
    one.left_stick_y, one.a = -0.5, True
    recorder.record("run", 0.001)
    row = recorder.last_row
    assert row["gamepad1.left_stick_y"] == -0.5 and row["gamepad1.right_trigger"] == 0.0
    assert row["gamepad1.a"] == 1 and row["gamepad1.b"] == 0  # buttons as 1 / 0
    assert len([c for c in row if c.startswith("gamepad1.")]) == len(fields(Gamepad))
    assert not any(column.startswith("gamepad2.") for column in row)  # never used
    one.left_stick_y, one.a = 0.0, False
    recorder.record("run", 0.001)
    assert recorder.last_row["gamepad1.left_stick_y"] == 0.0  # logged on, back at rest
    assert recorder.last_row["gamepad1.a"] == 0
    assert recorder.units(["gamepad1.a", "gamepad1.left_stick_y"]) == {
        "gamepad1.a": "",
        "gamepad1.left_stick_y": "",
    }


def test_a_gamepad_is_idle_again_once_every_input_is_back_at_rest():
    pad = Gamepad()
    pad.right_trigger = 0.4
    pad.x = True
    assert not pad.is_idle()
    pad.right_trigger = 0.0
    assert not pad.is_idle()  # x still pressed
    pad.x = False
    assert pad.is_idle() and pad.is_idle()
    pad.left_stick_x = -1.0  # touched again after a check found it at rest
    assert not pad.is_idle()
    pad.reset()
    assert pad.is_idle()
    assert pad == Gamepad() and "touched" not in repr(pad)  # not a field


@pytest.mark.parametrize("item", fields(Gamepad), ids=lambda item: item.name)
def test_any_one_input_away_from_rest_makes_a_gamepad_used(parts, item):
    clock, backend, telemetry = parts
    one, two = Gamepad(), Gamepad()
    assert one.is_idle()
    setattr(two, item.name, True if item.type == "bool" else -0.25)
    assert not two.is_idle()
    recorder = LoopRecorder(clock, telemetry, gamepads=(one, two), notes=[])
    recorder.record("run", 0.001)
    assert recorder.last_row[f"gamepad2.{item.name}"] in (1, -0.25)
    assert not any(column.startswith("gamepad1.") for column in recorder.last_row)


def test_gamepad1s_columns_come_first_whichever_is_used_first(parts):
    clock, backend, telemetry = parts
    one, two = Gamepad(), Gamepad()
    recorder = LoopRecorder(clock, telemetry, gamepads=(one, two), notes=[])
    two.b = True
    recorder.record("run", 0.001)
    one.x = True
    recorder.record("run", 0.001)
    pads = [column for column in recorder.last_row if column.startswith("gamepad")]
    assert pads[0] == "gamepad1.left_stick_x" and pads[-1] == "gamepad2.right_stick_button"
    assert recorder.last_row["gamepad1.x"] == 1 and recorder.last_row["gamepad2.b"] == 1


def test_after_keep_sources_the_rows_and_units_outlive_the_schedulers_reset(parts):
    clock, backend, telemetry = parts
    Lift()
    CommandScheduler.get_instance().add_log_source(PathSource())
    recorder = LoopRecorder(clock, telemetry, notes=[])
    recorder.attach(backend)
    recorder.keep_sources()
    CommandScheduler.reset_instance()  # what a CommandOpMode's stop does
    recorder.record("end", None)
    assert recorder.last_row["lift.height"] == 0.25 and recorder.last_row["loop_us"] is None
    assert recorder.units(["lift.height"]) == {"lift.height": "m"}
    assert [item for s in recorder.kept_sources for item in s.plot_items()] == ["planned path"]


def test_each_row_goes_to_the_csv_and_to_every_observer_as_it_is_recorded(parts, tmp_path):
    clock, backend, telemetry = parts
    writer = RunLogWriter(tmp_path / "log.csv")
    seen: list[dict] = []
    recorder = LoopRecorder(clock, telemetry, writer=writer, observers=[seen.append], notes=[])
    recorder.attach(backend)
    for _ in range(3):
        clock.advance(0.01)
        recorder.record("run", 0.001)
    assert [row["time"] for row in seen] == [0.01, 0.02, 0.03]
    writer.close()
    assert [row["time"] for row in read_csv(tmp_path / "log.csv")] == [0.01, 0.02, 0.03]


def test_an_observer_that_raises_is_dropped_and_noted_and_the_others_still_get_every_row(parts):
    clock, backend, telemetry = parts

    def broken_view(row):
        if row["time"] >= 0.02:
            raise ConnectionError("browser went away")

    seen: list[float] = []
    notes: list[str] = []
    recorder = LoopRecorder(
        clock, telemetry, observers=[broken_view, lambda row: seen.append(row["time"])], notes=notes
    )
    recorder.attach(backend)
    for _ in range(4):
        clock.advance(0.01)
        recorder.record("run", 0.001)
    assert seen == [0.01, 0.02, 0.03, 0.04]
    assert notes == [
        "observer test_an_observer_that_raises_is_dropped_and_noted_and_the_others_still_get_"
        "every_row.<locals>.broken_view dropped at t=0.020 s: ConnectionError: browser went away"
    ]
