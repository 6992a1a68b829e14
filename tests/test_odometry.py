"""Odometry against exact analytic motion, reset without jumps, and the subsystem / factory."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest
from hypothesis import given
from hypothesis import strategies as st

from robotlib.command import CommandScheduler, Subsystem
from robotlib.config import robot_config_from_string
from robotlib.errors import ConfigError
from robotlib.geometry import Pose2d, wrap_angle
from robotlib.hardware import Encoder, HardwareMap, Imu, Motor
from robotlib.odometry import (
    DifferentialOdometry,
    HolonomicOdometry,
    OdometrySubsystem,
    create_odometry,
)

TRACK = 0.3
OFFSET = -0.1
TOL = 1e-9


# ----------------------------------------------------------------------- the true motion


@dataclass
class Robot:
    """The exact pose and exact wheel distances of a robot moving in constant twists."""

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0  # unwrapped
    left: float = 0.0
    right: float = 0.0
    perpendicular: float = 0.0
    track_width: float = TRACK
    offset: float = OFFSET

    def move(self, vx: float, vy: float, omega: float, dt: float) -> None:
        """Hold robot-frame (vx, vy, omega) for dt, integrating the field-frame velocity
        R(theta(t)) (vx, vy) in closed form (independent of Pose2d.exp)."""
        half = omega * dt / 2.0
        mid = self.theta + half
        # integral of (cos, sin)(theta0 + omega t) over [0, dt], as sum-to-product (no 0/0)
        chord = dt * (math.sin(half) / half if half != 0.0 else 1.0)
        ic, is_ = chord * math.cos(mid), chord * math.sin(mid)
        self.x += vx * ic - vy * is_
        self.y += vx * is_ + vy * ic
        self.theta += omega * dt
        # wheel tread speeds are constant in the robot frame during a constant twist
        self.left += (vx - omega * self.track_width / 2.0) * dt
        self.right += (vx + omega * self.track_width / 2.0) * dt
        self.perpendicular += (vy + omega * self.offset) * dt

    @property
    def pose(self) -> Pose2d:
        return Pose2d(self.x, self.y, wrap_angle(self.theta))  # theta runs on past a turn


def assert_pose(actual: Pose2d, expected: Pose2d, tol: float = TOL) -> None:
    assert actual.is_close(expected, tol), f"{actual} != {expected}"


finite_speed = st.floats(-2.0, 2.0, allow_nan=False)
segment_kind = st.sampled_from(["arc", "straight", "strafe", "spin", "tiny_turn"])


@st.composite
def segments(draw: st.DrawFn, holonomic: bool = True) -> tuple[float, float, float, float, int]:
    """(vx, vy, omega, duration, updates): a constant-twist stretch of motion."""
    kind = draw(segment_kind)
    vx, vy = draw(finite_speed), draw(finite_speed) if holonomic else 0.0
    omega = draw(st.floats(-6.0, 6.0))
    if kind == "straight":
        omega = 0.0
    elif kind == "strafe":
        vx, omega = 0.0, 0.0
    elif kind == "spin":
        vx = vy = 0.0
    elif kind == "tiny_turn":
        omega = draw(st.floats(-1e-5, 1e-5))
    duration = draw(st.floats(0.001, 0.5))
    return vx, vy, omega, duration, draw(st.integers(1, 4))


# ------------------------------------------------------------------------------ holonomic


ORIGIN = Pose2d()


def holonomic_for(robot: Robot, initial_pose: Pose2d = ORIGIN) -> HolonomicOdometry:
    return HolonomicOdometry(
        lambda: robot.left,
        lambda: robot.right,
        lambda: robot.perpendicular,
        track_width=robot.track_width,
        perpendicular_offset=robot.offset,
        initial_pose=initial_pose,
    )


@given(
    st.lists(segments(), min_size=1, max_size=12),
    st.floats(0.1, 0.6),
    st.floats(-0.3, 0.3),
)
def test_holonomic_matches_exact_motion(
    path: list[tuple[float, float, float, float, int]], track_width: float, offset: float
) -> None:
    robot = Robot(track_width=track_width, offset=offset)
    odometry = holonomic_for(robot)
    for vx, vy, omega, duration, updates in path:
        for _ in range(updates):  # each update sees one constant twist
            robot.move(vx, vy, omega, duration / updates)
            pose = odometry.update()
            assert_pose(pose, robot.pose)
    assert odometry.pose is pose


def test_holonomic_known_moves() -> None:
    robot = Robot()
    odometry = holonomic_for(robot)
    robot.move(1.0, 0.0, 0.0, 1.0)
    assert_pose(odometry.update(), Pose2d(1.0, 0.0, 0.0))
    robot.move(0.0, 0.5, 0.0, 1.0)  # strafe left
    assert_pose(odometry.update(), Pose2d(1.0, 0.5, 0.0))
    robot.move(0.0, 0.0, math.pi / 2, 1.0)  # quarter turn on the spot
    assert_pose(odometry.update(), Pose2d(1.0, 0.5, math.pi / 2))
    # the perpendicular wheel (behind the centre) rolled while spinning; it is compensated
    assert robot.perpendicular == pytest.approx(0.5 + OFFSET * math.pi / 2)
    robot.move(1.0, 0.0, 0.0, 1.0)  # now "forward" is field +y
    assert_pose(odometry.update(), Pose2d(1.0, 1.5, math.pi / 2))


def test_holonomic_half_circle() -> None:
    robot = Robot()
    odometry = holonomic_for(robot)
    for _ in range(100):
        robot.move(math.pi / 2, 0.0, math.pi / 2, 0.02)  # radius-1 circle, CCW
        odometry.update()
    assert_pose(odometry.pose, Pose2d(0.0, 2.0, math.pi))


def test_holonomic_starts_from_initial_pose_with_nonzero_readings() -> None:
    robot = Robot(left=5.0, right=-3.0, perpendicular=2.0)  # readings before the opmode
    start = Pose2d(1.0, -2.0, 0.5)
    odometry = holonomic_for(robot, start)
    assert odometry.update() == start
    robot.move(0.2, 0.0, 0.0, 1.0)
    expected = Pose2d(1.0 + 0.2 * math.cos(0.5), -2.0 + 0.2 * math.sin(0.5), 0.5)
    assert_pose(odometry.update(), expected)


def test_holonomic_reset_pose_does_not_jump() -> None:
    robot = Robot()
    odometry = holonomic_for(robot)
    robot.move(0.7, -0.3, 1.1, 1.0)
    odometry.update()
    robot.move(0.4, 0.2, 0.3, 0.5)  # travel not yet seen by an update: discarded by the reset
    assert robot.left != 0.0 and robot.right != 0.0 and robot.perpendicular != 0.0
    here = Pose2d(2.0, 1.0, -0.5)
    odometry.reset_pose(here)
    assert odometry.pose == here
    assert odometry.update() == here  # no wheel motion since the reset: no jump
    before = Robot(
        x=2.0,
        y=1.0,
        theta=-0.5,
        left=robot.left,
        right=robot.right,
        perpendicular=robot.perpendicular,
    )
    for r in (robot, before):
        r.move(0.5, 0.1, -0.4, 0.3)
    assert_pose(odometry.update(), before.pose)


def test_holonomic_update_from_distances() -> None:
    odometry = HolonomicOdometry(
        lambda: 0.0, lambda: 0.0, lambda: 0.0, track_width=TRACK, perpendicular_offset=OFFSET
    )
    robot = Robot()
    robot.move(0.3, 0.1, 0.8, 0.5)
    pose = odometry.update_from_distances(robot.left, robot.right, robot.perpendicular)
    assert_pose(pose, robot.pose)


@pytest.mark.parametrize("wheel", ["left", "right", "perpendicular"])
def test_holonomic_rejects_nan_readings(wheel: str) -> None:
    robot = Robot()
    odometry = holonomic_for(robot)
    readings = {"left": 0.1, "right": 0.1, "perpendicular": 0.0, wheel: math.nan}
    with pytest.raises(ValueError, match=wheel):
        odometry.update_from_distances(**readings)
    assert odometry.pose == Pose2d()
    robot.move(0.1, 0.0, 0.0, 1.0)
    assert_pose(odometry.update(), Pose2d(0.1, 0.0, 0.0))  # state untouched by the failure


def test_holonomic_construction_errors() -> None:
    zero = lambda: 0.0  # noqa: E731
    with pytest.raises(ValueError, match="track_width"):
        HolonomicOdometry(zero, zero, zero, track_width=0.0, perpendicular_offset=0.0)
    with pytest.raises(ValueError, match="perpendicular_offset"):
        HolonomicOdometry(zero, zero, zero, track_width=0.3, perpendicular_offset=math.nan)
    with pytest.raises(TypeError, match="perpendicular"):
        HolonomicOdometry(zero, zero, 0.0, track_width=0.3, perpendicular_offset=0.0)
    with pytest.raises(TypeError, match="initial_pose"):
        HolonomicOdometry(
            zero,
            zero,
            zero,
            track_width=0.3,
            perpendicular_offset=0.0,
            initial_pose=(0, 0, 0),
        )


# --------------------------------------------------------------------------- differential


@given(st.lists(segments(holonomic=False), min_size=1, max_size=12), st.floats(0.1, 0.8))
def test_differential_matches_exact_motion(
    path: list[tuple[float, float, float, float, int]], track_width: float
) -> None:
    robot = Robot(track_width=track_width)
    odometry = DifferentialOdometry(
        lambda: robot.left, lambda: robot.right, track_width=track_width
    )
    with_imu = DifferentialOdometry(
        lambda: robot.left,
        lambda: robot.right,
        track_width=track_width,
        heading=lambda: wrap_angle(robot.theta),  # an IMU reads wrapped heading
    )
    for vx, _, omega, duration, updates in path:
        for _ in range(updates):
            robot.move(vx, 0.0, omega, duration / updates)
            assert_pose(odometry.update(), robot.pose)
            assert_pose(with_imu.update(), robot.pose)


def test_differential_heading_comes_from_the_sensor() -> None:
    wheels = {"left": 0.0, "right": 0.0}
    imu = {"heading": 1.0}  # the IMU does not read zero at the start
    odometry = DifferentialOdometry(
        lambda: wheels["left"],
        lambda: wheels["right"],
        track_width=TRACK,
        heading=lambda: imu["heading"],
    )
    assert odometry.uses_heading_sensor
    assert odometry.update() == Pose2d()  # the initial pose holds, whatever the IMU reads
    imu["heading"] = 1.3  # turned 0.3 rad CCW while the wheels slipped (no wheel travel)
    assert_pose(odometry.update(), Pose2d(0.0, 0.0, 0.3))
    wheels["left"] = wheels["right"] = 0.5  # straight ahead at heading 0.3
    assert_pose(odometry.update(), Pose2d(0.5 * math.cos(0.3), 0.5 * math.sin(0.3), 0.3))


def test_differential_sensor_heading_across_the_wrap() -> None:
    robot = Robot()
    start = Pose2d(0.0, 0.0, math.pi - 0.05)
    imu = {"heading": 3.0}
    odometry = DifferentialOdometry(
        lambda: robot.left, lambda: robot.right, track_width=TRACK, heading=lambda: imu["heading"]
    )
    odometry.reset_pose(start)
    imu["heading"] = wrap_angle(3.0 + 0.1)  # reads about -3.08: a 0.1 rad CCW turn
    robot.move(0.0, 0.0, 0.1, 1.0)
    pose = odometry.update()
    assert pose.rotation.is_close(start.rotation + Pose2d(0, 0, 0.1).rotation, TOL)


@pytest.mark.parametrize("use_imu", [False, True])
def test_differential_reset_pose_does_not_jump(use_imu: bool) -> None:
    robot = Robot()
    # an IMU zeroed somewhere else entirely: it reads the true heading plus 2 rad
    heading = (lambda: wrap_angle(robot.theta + 2.0)) if use_imu else None
    odometry = DifferentialOdometry(
        lambda: robot.left, lambda: robot.right, track_width=TRACK, heading=heading
    )
    robot.move(0.5, 0.0, 0.7, 1.0)
    odometry.update()
    here = Pose2d(-1.0, 3.0, 2.5)
    odometry.reset_pose(here)
    assert odometry.update() == here
    truth = Robot(x=-1.0, y=3.0, theta=2.5, left=robot.left, right=robot.right)
    for r in (robot, truth):
        r.move(0.3, 0.0, -0.6, 0.5)
    assert_pose(odometry.update(), truth.pose)


def test_differential_update_from_distances_heading_rules() -> None:
    plain = DifferentialOdometry(lambda: 0.0, lambda: 0.0, track_width=TRACK)
    with pytest.raises(ValueError, match="heading"):
        plain.update_from_distances(0.1, 0.1, 0.2)
    imu = DifferentialOdometry(lambda: 0.0, lambda: 0.0, track_width=TRACK, heading=lambda: 0.0)
    with pytest.raises(ValueError, match="heading"):
        imu.update_from_distances(0.1, 0.1)
    with pytest.raises(ValueError, match="heading"):
        imu.update_from_distances(0.1, 0.1, math.nan)
    with pytest.raises(ValueError, match="right"):
        imu.update_from_distances(0.1, math.inf, 0.0)
    assert_pose(imu.update_from_distances(0.1, 0.1, 0.0), Pose2d(0.1, 0.0, 0.0))


# ------------------------------------------------------------------ subsystem and factory


def test_subsystem_updates_every_scheduler_run() -> None:
    robot = Robot()
    subsystem = OdometrySubsystem(holonomic_for(robot))
    assert isinstance(subsystem, Subsystem)
    scheduler = CommandScheduler.get_instance()
    robot.move(0.2, 0.1, 0.0, 1.0)
    scheduler.run()
    assert_pose(subsystem.pose, Pose2d(0.2, 0.1, 0.0))
    assert subsystem.log_values() == pytest.approx({"est_x": 0.2, "est_y": 0.1, "est_heading": 0.0})
    subsystem.reset_pose(Pose2d(5.0, 5.0, 1.0))
    scheduler.run()
    assert subsystem.pose == Pose2d(5.0, 5.0, 1.0)
    assert set(subsystem.log_values()) == {"est_x", "est_y", "est_heading"}
    with pytest.raises(TypeError):
        OdometrySubsystem(object())


def test_the_pose_read_is_the_one_update_returned_until_the_next_update() -> None:
    robot = Robot()
    odometry = holonomic_for(robot)
    robot.move(0.3, 0.0, 0.5, 0.2)
    pose = odometry.update()
    assert odometry.pose is pose and type(pose) is Pose2d
    robot.move(0.3, 0.0, 0.5, 0.2)
    OdometrySubsystem(odometry).periodic()
    assert odometry.pose != pose  # the subsystem moved the same odometry
    assert_pose(odometry.pose, robot.pose)
    start = Pose2d(1.0, 2.0, 0.5)
    odometry.reset_pose(start)
    assert odometry.pose is start


def test_the_subsystem_runs_an_odometry_subclass_own_update_and_pose() -> None:
    class Counting(HolonomicOdometry):
        __slots__ = ("updates",)

        def update(self) -> Pose2d:
            self.updates = getattr(self, "updates", 0) + 1
            return super().update()

    class Shifted(HolonomicOdometry):
        __slots__ = ()

        @property
        def pose(self) -> Pose2d:
            return super().pose.transform_by(Pose2d(1.0, 0.0, 0.0))

    robot = Robot()
    kwargs = {"track_width": robot.track_width, "perpendicular_offset": robot.offset}
    readings = (lambda: robot.left, lambda: robot.right, lambda: robot.perpendicular)
    counting = OdometrySubsystem(Counting(*readings, **kwargs))
    shifted = OdometrySubsystem(Shifted(*readings, **kwargs))
    robot.move(0.2, 0.0, 0.0, 1.0)
    CommandScheduler.get_instance().run()
    assert counting.odometry.updates == 1  # type: ignore[attr-defined]  # Counting's own
    assert counting.log_values() == pytest.approx({"est_x": 0.2, "est_y": 0.0, "est_heading": 0.0})
    assert shifted.log_values() == pytest.approx({"est_x": 1.2, "est_y": 0.0, "est_heading": 0.0})


class FakeEncoder(Encoder):
    def __init__(self, name: str, ticks_per_rev: float, wheel_radius: float, inverted: bool):
        super().__init__(name, ticks_per_rev, wheel_radius, inverted)
        self.raw = 0

    def _raw_ticks(self) -> int:
        return self.raw


class FakeMotor(Motor):
    def __init__(self, name: str, max_velocity: float, inverted: bool = False):
        super().__init__(name, max_velocity, inverted)
        self.raw_position = 0.0

    def _apply_power(self, power: float) -> None:
        self.last = power

    def _apply_velocity(self, velocity: float) -> None:
        self.last = velocity

    def _raw_position(self) -> float:
        return self.raw_position

    def _raw_velocity(self) -> float:
        return 0.0


class FakeImu(Imu):
    def __init__(self, name: str):
        super().__init__(name)
        self.raw = 0.0

    def _raw_heading(self) -> float:
        return self.raw

    def _raw_angular_velocity(self) -> float:
        return 0.0


DEVICES = """
name: test
devices:
  l: {type: motor, max_velocity: 20}
  r: {type: motor, max_velocity: 20, inverted: true}
  odo_left: {type: encoder, ticks_per_rev: 1000, wheel_radius: 0.02}
  odo_right: {type: encoder, ticks_per_rev: 1000, wheel_radius: 0.02}
  odo_perp: {type: encoder, ticks_per_rev: 1000, wheel_radius: 0.02, inverted: true}
  imu: {type: imu}
drivebase:
  type: differential
  track_width: 0.4
  wheel_radius: 0.05
  motors: {left: l, right: r}
"""
THREE_WHEEL = (
    DEVICES
    + """\
odometry:
  type: three_wheel
  left: odo_left
  right: odo_right
  perpendicular: odo_perp
  track_width: 0.3
  perpendicular_offset: -0.1
"""
)
DIFF_MOTORS = (
    DEVICES
    + """\
odometry:
  type: differential
  left: l
  right: r
  track_width: 0.4
  imu: imu
"""
)


def build(text: str) -> tuple[object, HardwareMap]:
    config = robot_config_from_string(text)
    hardware_map = HardwareMap()
    for device in config.devices.values():
        if device.type == "motor":
            hardware_map.add(FakeMotor(device.name, device.max_velocity, device.inverted))
        elif device.type == "encoder":
            hardware_map.add(
                FakeEncoder(device.name, device.ticks_per_rev, device.wheel_radius, device.inverted)
            )
        else:
            hardware_map.add(FakeImu(device.name))
    return config, hardware_map


def test_create_odometry_three_wheel() -> None:
    config, hardware_map = build(THREE_WHEEL)
    subsystem = create_odometry(config, hardware_map)
    assert isinstance(subsystem, OdometrySubsystem)
    odometry = subsystem.odometry
    assert isinstance(odometry, HolonomicOdometry)
    assert odometry.track_width == 0.3 and odometry.perpendicular_offset == -0.1
    per_tick = 2 * math.pi * 0.02 / 1000
    hardware_map.get(Encoder, "odo_left").raw = 1000
    hardware_map.get(Encoder, "odo_right").raw = 1000
    hardware_map.get(Encoder, "odo_perp").raw = -500  # inverted
    subsystem.periodic()
    assert_pose(subsystem.pose, Pose2d(1000 * per_tick, 500 * per_tick, 0.0))


def test_create_odometry_differential_on_drive_motors_and_imu() -> None:
    config, hardware_map = build(DIFF_MOTORS)
    subsystem = create_odometry(config, hardware_map)
    assert isinstance(subsystem, OdometrySubsystem)
    odometry = subsystem.odometry
    assert isinstance(odometry, DifferentialOdometry) and odometry.uses_heading_sensor
    hardware_map.get(Motor, "l").raw_position = 10.0
    hardware_map.get(Motor, "r").raw_position = -10.0  # inverted
    subsystem.periodic()
    assert_pose(subsystem.pose, Pose2d(0.5, 0.0, 0.0))  # 10 rad * 0.05 m, heading from the IMU
    hardware_map.get(Imu, "imu").raw = 0.25
    subsystem.periodic()
    assert subsystem.pose.heading == pytest.approx(0.25)


def test_differential_from_config_needs_wheel_radius_for_motors() -> None:
    config, hardware_map = build(DIFF_MOTORS)
    with pytest.raises(ConfigError, match="wheel_radius"):
        DifferentialOdometry.from_config(config.odometry, hardware_map)  # type: ignore[attr-defined]  # build() returns its config as an object
    odometry = DifferentialOdometry.from_config(config.odometry, hardware_map, 0.05)  # type: ignore[attr-defined]  # build() returns its config as an object
    assert odometry.pose == Pose2d()
    with pytest.raises(ConfigError, match="three_wheel"):
        HolonomicOdometry.from_config(config.odometry, hardware_map)  # type: ignore[attr-defined]  # build() returns its config as an object


def test_create_odometry_without_a_section_says_so() -> None:
    config, hardware_map = build(DEVICES)
    with pytest.raises(ConfigError, match="no 'odometry' section"):
        create_odometry(config, hardware_map)


def test_from_config_missing_device() -> None:
    config, _ = build(THREE_WHEEL)
    with pytest.raises(ConfigError, match="odo_left"):
        create_odometry(config, HardwareMap())
