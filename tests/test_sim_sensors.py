"""Simulated sensors: tick quantisation, inversion, seeded noise, IMU drift."""

from __future__ import annotations

import math
import random
from pathlib import Path

import pytest

from robotlib.clock import SimClock
from robotlib.config import load_robot_config
from robotlib.hardware import Encoder, Imu, Motor
from sim.backend import SimBackend
from sim.encoder import DeadWheelMount, SimEncoder
from sim.imu import SimImu
from sim.motor import SimMotor

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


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


def test_inverted_encoder_counts_backwards_raw_but_reads_forward():
    wheel = encoder(inverted=True)
    wheel.roll(0.010, 0.0, 0.0)
    wheel.sample()
    assert wheel._raw_ticks() == -10
    assert wheel.ticks == 10


def test_inverted_motor_turns_its_wheel_against_the_raw_command():
    motor = SimMotor("m", 30.0, inverted=True)
    motor.set_velocity(10.0)
    assert motor.wheel_command.value == 10.0  # the physical wheel
    motor.advance_to(0.0)
    motor.advance_to(0.5)
    assert motor.position == pytest.approx(5.0)
    assert motor.velocity == pytest.approx(10.0)
    assert motor._raw_velocity() == pytest.approx(-10.0)


def test_mecanum_with_inverted_right_motors_drives_straight():
    clock = SimClock()
    backend = SimBackend.from_preset(load_robot_config(EXAMPLES / "mecanum.yaml"), clock, "ideal")
    motors = [backend.hardware_map.get(Motor, n) for n in ("fl", "fr", "bl", "br")]
    for motor in motors:
        motor.set_velocity(10.0)
    backend.write()
    clock.advance(1.0)
    backend.read()
    pose = backend.ground_truth()
    assert pose.x == pytest.approx(10.0 * 0.048)
    assert abs(pose.y) < 1e-12 and abs(pose.heading) < 1e-12
    for motor in motors:
        assert motor.velocity == pytest.approx(10.0)
        assert motor.position == pytest.approx(10.0)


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
