"""Simulated sensors: tick quantisation, mounting and inversion, slip, seeded noise, IMU drift."""

from __future__ import annotations

import math
import random
from pathlib import Path

import pytest

from robotlib.clock import SimClock
from robotlib.config import load_robot_config, robot_config_from_string
from robotlib.hardware import Encoder, Imu, Motor
from sim.backend import SimBackend
from sim.motor import SimMotor
from sim.sensors.encoder import DeadWheelMount, SimEncoder, roll_and_sample_all
from sim.sensors.gaussian import BLOCK, standard_normal
from sim.sensors.imu import SimImu

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
MECANUM = (EXAMPLES / "mecanum.yaml").read_text()
#: One count of the simulated motor encoders (537.7 per revolution), in rad.
COUNT = 2 * math.pi / 537.7


def encoder(**kwargs) -> SimEncoder:
    options = {"mount": DeadWheelMount(0.0, 0.0, 0.0)} | kwargs
    return SimEncoder("e", 1000, 0.5 / math.pi, **options)  # 1 mm per tick


def test_ticks_are_whole_and_quantisation_does_not_accumulate():
    wheel = encoder()
    assert wheel.distance_per_tick == pytest.approx(0.001)
    for _ in range(10):
        wheel.roll(0.0003, 0.0, 0.0)  # 0.3 tick per reading
        wheel.sample()
    assert wheel.ticks == 3
    assert wheel.distance == pytest.approx(0.003)
    wheel.roll(0.0004, 0.0, 0.0)
    wheel.sample()
    assert wheel.ticks == 3  # 3.4 ticks rolled
    wheel.roll(0.0002, 0.0, 0.0)
    wheel.sample()
    assert wheel.ticks == 4


def test_dead_wheel_measures_its_contact_point_along_its_direction():
    # 0.2 m left of centre, rolling along +x: a CCW turn moves it backwards
    left = encoder(mount=DeadWheelMount(0.0, 0.2, 0.0))
    left.roll(0.5, 0.3, 1.0)
    assert left.true_travel == pytest.approx(0.5 - 0.2)
    # 0.1 m behind centre, rolling along +y: a CCW turn moves it toward -y
    perp = encoder(mount=DeadWheelMount(-0.1, 0.0, math.pi / 2))
    perp.roll(0.5, 0.3, 1.0)
    assert perp.true_travel == pytest.approx(0.3 - 0.1)


@pytest.mark.parametrize("lifted", [False, True])
def test_roll_and_sample_all_is_a_roll_then_a_sample(lifted):
    """The backend's one call a read draws the same slip and noise as the two calls."""
    options = {"mount": DeadWheelMount(0.05, 0.2, 0.3), "slip": 0.01, "noise": 0.002}
    one = encoder(rng=random.Random(7), **options)
    two = encoder(rng=random.Random(7), **options)
    one.lifted = two.lifted = lifted
    for step in range(50):
        increment = (0.003 * math.sin(step), 0.001 * step, 0.02 * math.cos(step))
        roll_and_sample_all((one,), *increment)
        two.roll(*increment)
        two.sample()
        assert (one.ticks, one.true_travel, one.measured_travel) == (
            two.ticks,
            two.true_travel,
            two.measured_travel,
        )
    assert (one.true_travel == 0.0) is lifted


@pytest.mark.parametrize(
    ("reversed_", "inverted", "raw", "ticks"),
    [
        (False, False, 10, 10),
        (True, True, -10, 10),
        (True, False, -10, -10),
        (False, True, 10, -10),
    ],
)
def test_encoder_counts_by_its_mounting_and_inverted_corrects_the_reading(
    reversed_, inverted, raw, ticks
):
    wheel = encoder(reversed=reversed_, inverted=inverted)
    wheel.roll(0.010, 0.0, 0.0)
    wheel.sample()
    assert wheel._raw_ticks() == raw
    assert wheel.ticks == ticks
    assert wheel.distance == pytest.approx(ticks * 0.001)


@pytest.mark.parametrize(
    ("reversed_", "inverted", "wheel_speed"),
    [(False, False, 10.0), (True, True, 10.0), (True, False, -10.0), (False, True, -10.0)],
)
def test_motor_turns_its_wheel_by_its_mounting_and_inverted_corrects_it(
    reversed_, inverted, wheel_speed
):
    motor = SimMotor("m", 30.0, inverted=inverted, reversed=reversed_)
    motor.set_velocity(10.0)
    assert motor.wheel_command.value == wheel_speed  # the physical wheel
    motor.advance_to(0.0)
    motor.advance_to(0.5)
    # the motor's own encoder sees the wheel through the same mounting and inversion
    assert motor.position == pytest.approx(5.0, abs=COUNT)
    assert motor.velocity == pytest.approx(10.0, abs=COUNT)
    assert motor._raw_velocity() == pytest.approx(-10.0 if inverted else 10.0, abs=COUNT)


def drive_all_wheels(text: str, speed: float = 10.0, seconds: float = 1.0) -> SimBackend:
    """An ideal-plant backend for config ``text`` after ``set_velocity(speed)`` on every drive
    motor for ``seconds``."""
    clock = SimClock()
    backend = SimBackend.from_preset(robot_config_from_string(text), clock, "ideal")
    for motor in backend.hardware_map.devices(Motor):
        motor.set_velocity(speed)
    backend.write()
    clock.advance(seconds)
    backend.read()
    return backend


def test_mecanum_with_inverted_right_motors_drives_straight():
    assert MECANUM.count(", inverted: true}") == 2  # fr and br, as on a real robot
    backend = drive_all_wheels(MECANUM)
    pose = backend.ground_truth()
    assert pose.x == pytest.approx(10.0 * 0.048)
    assert abs(pose.y) < 1e-12 and abs(pose.heading) < 1e-12
    for name in ("fl", "fr", "bl", "br"):
        motor = backend.hardware_map.get(Motor, name)
        assert motor.velocity == pytest.approx(10.0, abs=COUNT)
        assert motor.position == pytest.approx(10.0, abs=COUNT)


def test_mecanum_without_inverted_right_motors_spins_on_the_spot():
    """The most common FTC wiring mistake: the right motors are mounted mirrored whatever the
    config says, so without ``inverted: true`` they run backwards and the robot spins CW."""
    text = MECANUM.replace(", inverted: true}", "}")
    assert ", inverted: true}" not in text
    backend = drive_all_wheels(text)
    pose = backend.ground_truth()
    assert pose.translation.norm() < 1e-9
    k = (0.36 + 0.30) / 2.0
    assert pose.heading == pytest.approx(-10.0 * 0.048 / k)
    # each motor still reads its own command back: the mistake shows in the motion only
    for name in ("fl", "fr", "bl", "br"):
        assert backend.hardware_map.get(Motor, name).velocity == pytest.approx(10.0, abs=COUNT)


def test_mounting_can_be_set_per_device_in_yaml():
    # A robot whose right motors are mounted like the left ones needs no inversion.
    text = MECANUM.replace(", inverted: true}", ", sim: {reversed: false}}")
    pose = drive_all_wheels(text).ground_truth()
    assert pose.x == pytest.approx(10.0 * 0.048) and abs(pose.heading) < 1e-12
    # A left motor mounted reversed and not inverted turns the robot.
    text = MECANUM.replace(
        "  fl: {type: motor, max_velocity: 32.7}",
        "  fl: {type: motor, max_velocity: 32.7, sim: {reversed: true}}",
    )
    assert drive_all_wheels(text).ground_truth().heading > 0.1
    # A dead wheel mounted reversed reads backwards unless inverted.
    text = MECANUM.replace(
        "  odo_left: {type: encoder, ticks_per_rev: 2000, wheel_radius: 0.024}",
        "  odo_left: {type: encoder, ticks_per_rev: 2000, wheel_radius: 0.024,"
        " sim: {reversed: true}}",
    )
    backend = drive_all_wheels(text)
    assert backend.hardware_map.get(Encoder, "odo_left").distance == pytest.approx(
        -10.0 * 0.048, abs=1e-4
    )
    assert backend.hardware_map.get(Encoder, "odo_right").distance == pytest.approx(
        10.0 * 0.048, abs=1e-4
    )
    inverted = text.replace(
        "wheel_radius: 0.024, sim: {reversed: true}}",
        "wheel_radius: 0.024, inverted: true, sim: {reversed: true}}",
    )
    backend = drive_all_wheels(inverted)
    assert backend.hardware_map.get(Encoder, "odo_left").distance == pytest.approx(
        10.0 * 0.048, abs=1e-4
    )


def slip_errors(slip: float, distance: float, step: float, seeds: int) -> list[float]:
    """Measured minus true travel of a dead wheel after rolling ``distance`` m forward in
    increments of ``step`` m (the travel of one control loop), one sample per seed."""
    errors = []
    for seed in range(seeds):
        wheel = encoder(slip=slip, rng=random.Random(seed))
        for _ in range(round(distance / step)):
            wheel.roll(step, 0.0, 0.0)
        errors.append(wheel.measured_travel - wheel.true_travel)
    return errors


@pytest.mark.parametrize("period", [0.01, 0.05])
def test_slip_is_a_random_walk_in_distance_whatever_the_loop_period(period):
    """0.2 % slip: the error after D m has std 0.002 * sqrt(D * 1 m) (2 mm after 1 m, 4.5 mm
    after 5 m), at 1 m/s with a 10 ms loop (10 mm increments) as with a 50 ms one (50 mm)."""
    slip, distance, seeds = 0.002, 5.0, 1000
    errors = slip_errors(slip, distance, 1.0 * period, seeds)
    std = math.sqrt(sum(e * e for e in errors) / len(errors))
    mean = sum(errors) / len(errors)
    expected = slip * math.sqrt(distance)
    # the sample std of 1000 Gaussian draws is within 10 % of the true one by > 4 sigma
    assert std == pytest.approx(expected, rel=0.1)
    assert abs(mean) < 4.0 * expected / math.sqrt(seeds)


def test_backend_slip_does_not_depend_on_the_loop_period():
    """Through the backend, the realistic preset's dead wheels after 2 m at 1 m/s: the same
    spread at a 10 ms and a 50 ms loop, 0.2 % of the distance at 1 m scaled by sqrt(2)."""
    config = robot_config_from_string(MECANUM.replace("ticks_per_rev: 2000", "ticks_per_rev: 1e7"))
    spreads = {}
    for period in (0.01, 0.05):
        errors = []
        for seed in range(150):
            clock = SimClock()
            backend = SimBackend.from_preset(
                config, clock, "ideal", seed=seed, slip=0.002, track_width_error=0.0
            )
            for motor in backend.hardware_map.devices(Motor):
                motor.set_velocity(1.0 / 0.048)  # 1 m/s
            for _ in range(round(2.0 / period)):
                backend.write()
                clock.advance(period)
                backend.read()
            wheel = backend.encoders["odo_left"]
            errors.append(wheel.distance - wheel.true_travel)
        spreads[period] = math.sqrt(sum(e * e for e in errors) / len(errors))
    expected = 0.002 * math.sqrt(2.0)
    for spread in spreads.values():
        assert spread == pytest.approx(expected, rel=0.25)


def test_noise_is_deterministic_for_a_seed():
    def readings(seed: int) -> list[int]:
        wheel = encoder(slip=0.01, noise=0.002, rng=random.Random(seed))
        out = []
        for _ in range(50):
            wheel.roll(0.01, 0.0, 0.0)
            wheel.sample()
            out.append(wheel.ticks)
        return out

    assert readings(3) == readings(3)
    assert readings(3) != readings(4)
    ideal = [10 * (k + 1) for k in range(50)]
    assert readings(3) != ideal


def test_backend_noise_is_deterministic_for_a_seed_and_differs_between_seeds():
    config = load_robot_config(EXAMPLES / "mecanum.yaml")

    def run(seed: int) -> list[tuple[int, ...]]:
        clock = SimClock()
        backend = SimBackend.from_preset(config, clock, "realistic", seed=seed, noise=1e-4)
        for name in ("fl", "fr", "bl", "br"):
            backend.hardware_map.get(Motor, name).set_power(0.6)
        out = []
        for _ in range(100):
            backend.write()
            clock.advance(0.01)
            backend.read()
            out.append(tuple(e.ticks for e in backend.hardware_map.devices(Encoder)))
        return out

    assert run(1) == run(1)
    assert run(1) != run(2)


def test_imu_drifts_at_its_rate_and_noise_does_not_accumulate():
    imu = SimImu("imu", drift=0.01, noise=0.001, rate_noise=0.0, rng=random.Random(0))
    imu.sample(0.5, 0.2, 10.0)
    assert imu.heading == pytest.approx(0.5 + 0.1, abs=0.005)
    assert imu.angular_velocity == pytest.approx(0.21)
    quiet = SimImu("imu", drift=-0.002)
    quiet.sample(0.0, 0.0, 100.0)
    assert quiet.heading == pytest.approx(-0.2)
    quiet.reset_heading()
    assert quiet.heading == 0.0


def test_backend_imu_reads_true_heading_plus_drift():
    config = load_robot_config(EXAMPLES / "mecanum.yaml")
    clock = SimClock()
    backend = SimBackend.from_preset(config, clock, "ideal", imu_drift=0.001)
    imu = backend.hardware_map.get(Imu, "imu")
    speeds = (-0.33, 0.33, -0.33, 0.33)  # 1 rad/s CCW
    for name, speed in zip(("fl", "fr", "bl", "br"), speeds, strict=True):
        backend.hardware_map.get(Motor, name).set_velocity(speed / 0.048)
    backend.write()
    clock.advance(2.0)
    backend.read()
    assert backend.ground_truth().heading == pytest.approx(2.0)
    assert imu.heading == pytest.approx(2.0 + 0.002)
    assert imu.angular_velocity == pytest.approx(1.0 + 0.001)


def test_the_noise_is_the_numbers_random_gauss_draws_and_leaves_the_generator_where_it_would():
    """The sensors' deviates, drawn in blocks, are ``random.gauss``'s from the same seed (to the
    last bit of libm's log, cos and sin), and a whole block moves the generator on as its draws
    would."""
    drawn, reference = random.Random("seed"), random.Random("seed")
    deviates = standard_normal(drawn)
    ours = [next(deviates) for _ in range(BLOCK + 10)]  # into the second block
    theirs = [reference.gauss() for _ in range(BLOCK + 10)]
    assert ours == pytest.approx(theirs, rel=1e-12, abs=1e-15)
    [reference.gauss() for _ in range(BLOCK - 10)]  # to the end of the second block
    assert drawn.getstate() == reference.getstate()


def test_a_generator_with_its_own_random_draws_the_noise():
    """A ``random.Random`` subclass that brings its own ``random()`` (a scripted or hardware
    generator) has the uniforms taken from it, not from the Mersenne Twister underneath."""

    class Quarter(random.Random):
        def random(self) -> float:
            return 0.25  # angle pi / 2, radius sqrt(-2 ln 0.75)

    deviates = standard_normal(Quarter(0))
    first, second = next(deviates), next(deviates)
    assert first == pytest.approx(0.0, abs=1e-12)
    assert second == pytest.approx(math.sqrt(-2.0 * math.log(0.75)))
