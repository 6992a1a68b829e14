"""``reader``: reading a property (or an attribute) through a callable taken once;
``keyed_reader``: reading it of many objects in one call."""

from __future__ import annotations

from pathlib import Path

import pytest

from robotlib.clock import SimClock
from robotlib.config import load_robot_config
from robotlib.hardware import Motor
from robotlib.property_reader import keyed_reader, reader
from sim.backend import SimBackend
from sim.motor import SimMotor

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


class Wheel:
    def __init__(self) -> None:
        self.turns = 0
        self.label = "left"

    @property
    def distance(self) -> float:
        return self.turns * 0.5


class ReversedWheel(Wheel):
    @property
    def distance(self) -> float:
        return -self.turns * 0.5


def test_a_reader_returns_the_property_as_it_is_at_each_call() -> None:
    wheel = Wheel()
    read = reader(wheel, "distance")
    assert read() == 0.0
    wheel.turns = 3
    assert read() == 1.5


def test_a_reader_follows_the_objects_own_class() -> None:
    wheel = ReversedWheel()
    wheel.turns = 2
    assert reader(wheel, "distance")() == -1.0


def test_a_plain_attribute_is_read_too() -> None:
    wheel = Wheel()
    read = reader(wheel, "label")
    wheel.label = "right"
    assert read() == "right"


def test_a_keyed_reader_reads_every_object_at_each_call_by_its_key() -> None:
    left, right = Wheel(), ReversedWheel()
    read = keyed_reader({"distance.left": left, "distance.right": right}, "distance")
    assert read() == {"distance.left": 0.0, "distance.right": -0.0}
    left.turns, right.turns = 2, 4
    assert read() == {"distance.left": 1.0, "distance.right": -2.0}
    assert list(read()) == ["distance.left", "distance.right"]  # in the mapping's order
    assert keyed_reader({}, "distance")() == {}


def _velocities_as_text(motors):
    return {key: repr(motor.velocity) for key, motor in motors.items()}


@pytest.mark.parametrize("preset", ["ideal", "physics"])
def test_the_simulated_motors_are_read_together_exactly_as_one_by_one(preset) -> None:
    """``SimMotor.velocity_reader``, which the run log uses: every value the bit-exact
    ``velocity`` (a negative zero too), an ``inverted`` set after the reader was made and a push
    on the robot included."""
    config = load_robot_config(EXAMPLES / "mecanum.yaml")
    clock = SimClock()
    backend = SimBackend.from_preset(config, clock, preset, seed=1)
    motors = {"velocity." + m.name: m for m in backend.hardware_map.devices(Motor)}
    read = keyed_reader(motors, "velocity")
    assert read.__qualname__.startswith("SimMotor.velocity_reader")  # the batch, not each
    seen = set()
    for loop in range(60):
        if loop == 20:
            motors["velocity.fr"].inverted = not motors["velocity.fr"].inverted
        if loop == 30:
            backend.plant.push(0.05, 0.02, 0.1, duration=0.1)
        backend.read()
        assert {key: repr(value) for key, value in read().items()} == _velocities_as_text(motors)
        seen.update(read().values())
        for index, motor in enumerate(motors.values()):
            motor.set_velocity(8.0 * (index - 1.5) * (1 if loop < 40 else 0))
        backend.write()
        clock.advance(0.01)
    assert len(seen) > 10  # the wheels turned at many speeds


def test_motors_that_cannot_be_read_together_are_read_one_by_one() -> None:
    free = SimMotor("intake", 10.0)  # no plant: it spins at its command
    free.set_velocity(2.0)
    other = SimMotor("lift", 10.0, inverted=True)
    other.set_velocity(1.0)
    read = keyed_reader({"intake": free, "lift": other}, "velocity")
    assert read() == {"intake": free.velocity, "lift": other.velocity}
    assert read()["lift"] == pytest.approx(1.0, abs=0.02)  # whole counts a second
