"""Scripted disturbances: shoves, grip loss, lifted dead wheels, from Python and YAML."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from robotlib.clock import SimClock
from robotlib.config import load_robot_config, robot_config_from_string
from robotlib.errors import ConfigError
from robotlib.geometry import ChassisSpeeds
from robotlib.hardware import Encoder, Motor
from sim.backend import SimBackend
from sim.disturbances import DeadWheelLift, GripLoss, Shove

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
MECANUM = (EXAMPLES / "mecanum.yaml").read_text()


@pytest.fixture(scope="module")
def mecanum():
    return load_robot_config(EXAMPLES / "mecanum.yaml")


def drive(backend, clock, seconds, speeds=(10.0, 10.0, 10.0, 10.0), period=0.01):
    """Run the read/write loop with constant wheel speeds (rad/s); returns per-loop samples."""
    names = ("fl", "fr", "bl", "br")
    wheels = [backend.hardware_map.get(Encoder, n) for n in ("odo_left", "odo_right", "odo_perp")]
    samples = []
    for _ in range(round(seconds / period)):
        for name, speed in zip(names, speeds, strict=True):
            backend.hardware_map.get(Motor, name).set_velocity(speed)
        backend.write()
        clock.advance(period)
        backend.read()
        samples.append((clock.now(), backend.ground_truth(), [w.ticks for w in wheels]))
    return samples


def test_shove_moves_the_true_pose_at_its_time_but_not_the_dead_wheels(mecanum):
    runs = {}
    for shoved in (False, True):
        clock = SimClock()
        backend = SimBackend.from_preset(mecanum, clock, "ideal")
        if shoved:
            backend.add_disturbance(Shove(time=0.505, dy=0.3, dheading=0.1))
        runs[shoved] = drive(backend, clock, 1.0)
    for (t, plain, ticks), (_, pushed, pushed_ticks) in zip(runs[False], runs[True], strict=True):
        assert pushed_ticks == ticks
        if t < 0.505:
            assert pushed == plain
        elif t > 0.515:
            assert pushed.y > 0.29 and pushed.heading == pytest.approx(0.1)
    # the shove lands at 0.505 s exactly: after it the robot drives on along heading 0.1
    t, pose, _ = runs[True][-1]
    speed = 10.0 * 0.048
    along = speed * (t - 0.505)
    assert pose.x == pytest.approx(speed * 0.505 + along * math.cos(0.1), abs=1e-12)
    assert pose.y == pytest.approx(0.3 + along * math.sin(0.1), abs=1e-12)


def test_grip_loss_in_the_ideal_plant_drops_the_wheel_from_the_kinematics(mecanum):
    clock = SimClock()
    backend = SimBackend.from_preset(mecanum, clock, "ideal")
    backend.add_disturbance(GripLoss(time=0.5, wheel="front_left", duration=0.5))
    samples = drive(backend, clock, 1.5, speeds=(10.0, 0.0, 0.0, 0.0))
    moved = {round(t, 2): pose for t, pose, _ in samples}
    assert moved[0.5].translation.norm() > 0.05
    assert moved[1.0].is_close(moved[0.5], 1e-12)  # only the slipping wheel was driving
    assert moved[1.5].translation.distance(moved[1.0].translation) > 0.05
    # the slipping wheel still spins at its command
    assert backend.hardware_map.get(Motor, "fl").velocity == pytest.approx(10.0)


def test_grip_loss_in_the_physics_plant_lets_the_wheel_spin_free(mecanum):
    clock = SimClock()
    backend = SimBackend.from_preset(mecanum, clock, "physics", latency_loops=0)
    backend.add_disturbance(GripLoss(time=1.005, wheel="fl", duration=0.5))
    drive(backend, clock, 1.0, speeds=(15.0, 15.0, 15.0, 15.0))
    assert backend.plant.gripping[0]
    drive(backend, clock, 0.4, speeds=(25.0, 15.0, 15.0, 15.0))
    assert not backend.plant.gripping[0]
    # the slipping wheel spins up to its own command; the other three still drive straight
    assert backend.hardware_map.get(Motor, "fl").velocity == pytest.approx(25.0, rel=0.01)
    assert backend.plant.velocity.vx == pytest.approx(15.0 * 0.048, rel=0.02)
    drive(backend, clock, 0.2, speeds=(15.0, 15.0, 15.0, 15.0))
    assert backend.plant.gripping[0]
    assert backend.plant.velocity.vx == pytest.approx(15.0 * 0.048, rel=0.02)


def test_regaining_grip_is_a_plastic_contact(mecanum):
    from sim.presets import make_plant

    plant = make_plant("physics", mecanum, latency_loops=0)
    plant.set_grip(0, False)
    plant.set_velocity(ChassisSpeeds(0.0, 0.0, 0.0))
    plant._free_speed[0] = 30.0  # a wheel spinning in the air, the robot at rest
    before = plant.kinetic_energy()
    plant.set_grip(0, True)
    after = plant.kinetic_energy()
    assert 0.0 < after < before
    assert plant.velocity.vx > 0.0  # the wheel's momentum went into the chassis


def test_lifted_dead_wheel_stops_measuring(mecanum):
    clock = SimClock()
    backend = SimBackend.from_preset(mecanum, clock, "ideal")
    backend.add_disturbance(DeadWheelLift(time=0.3, encoder="odo_left", duration=0.4))
    samples = {round(t, 2): ticks for t, _, ticks in drive(backend, clock, 1.0)}
    assert samples[0.3][0] == samples[0.7][0] > 0
    assert samples[0.7][1] > samples[0.3][1]
    assert samples[1.0][0] > samples[0.7][0]


def test_disturbances_from_yaml():
    text = MECANUM.replace(
        "  disturbances: []",
        "  disturbances:\n"
        "    - {time: 0.2, type: shove, dx: 0.0, dy: 0.3, dheading: 0.0}\n"
        "    - {time: 0.4, type: grip_loss, wheel: front_left, duration: 0.5}\n"
        "    - {time: 0.6, type: lift, encoder: odo_perp, duration: 0.2}\n",
    )
    config = robot_config_from_string(text, "mecanum.yaml")
    clock = SimClock()
    backend = SimBackend(config, clock)
    assert [type(d).__name__ for d in backend.settings.disturbances] == [
        "Shove",
        "GripLoss",
        "DeadWheelLift",
    ]
    drive(backend, clock, 0.3)
    assert backend.ground_truth().y == pytest.approx(0.3, abs=1e-6)
    drive(backend, clock, 0.2)
    assert not backend.plant.gripping[0]
    drive(backend, clock, 0.5)
    assert backend.plant.gripping[0]


def test_unknown_wheel_or_encoder_is_a_config_error(mecanum):
    backend = SimBackend.from_preset(mecanum, SimClock(), "ideal")
    with pytest.raises(ConfigError, match="front_left"):
        backend.add_disturbance(GripLoss(time=1.0, wheel="middle", duration=0.5))
    with pytest.raises(ConfigError, match="odo_perp"):
        backend.add_disturbance(DeadWheelLift(time=1.0, encoder="odo_middle", duration=0.5))
    with pytest.raises(ValueError, match="duration"):
        GripLoss(time=1.0, wheel="fl", duration=0.0)
