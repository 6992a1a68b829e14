"""``SimBackend``: the ``sim`` hardware backend, a simulated robot behind a ``HardwareMap``.

Each loop the runner calls ``read()`` (the plant is integrated up to ``clock.now()`` under the
commands latched at the last ``write()``, scripted disturbances happen at their exact times, then
every sensor takes a reading) and ``write()`` (the commands now set on the drive motors are latched
into the plant, through its latency buffer). The hardware map holds a ``SimMotor`` per motor, a
``SimEncoder`` per encoder and a ``SimImu`` per IMU of the robot config; settings come from the
config's ``sim:`` section (``sim.settings``) or from a named preset (``from_preset``).

Each device is mounted as its ``sim: {reversed: ...}`` says (``sim.settings``: the right-side drive
motors are mirrored by default), independently of the config's ``inverted`` flags, so a wrong
``inverted`` shows in the simulator as it would on the robot.

Ground truth is the plant's pose; ``log_values()`` gives it as ``true_x``, ``true_y`` (m) and
``true_heading`` (rad, wrapped), and on the physics plant the battery's ``bus_voltage`` (V),
which the runner logs every loop. With ``sim: {trace: true}``
``trace`` also keeps ``(t, x, y, heading)`` of every read (off by default: it duplicates the log).
"""

from __future__ import annotations

import importlib.util
import math
import random
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from robotlib.errors import ConfigError
from robotlib.geometry import Pose2d, Translation2d, wrap_angle
from robotlib.hardware.backend import Backend
from robotlib.plot_items import PlannedPath
from sim.disturbances import DeadWheelLift, Disturbance, DisturbanceSchedule, GripLoss
from sim.motor import SimMotor
from sim.plants.physics import PhysicsPlant
from sim.plants.presets import build_plant
from sim.sensors.encoder import SimEncoder, roll_and_sample_all
from sim.sensors.imu import SimImu
from sim.settings import (
    MIRRORED_ROLES,
    MotorDeviceSettings,
    SimSettings,
    check_section,
    preset_settings,
    read_settings,
    wheel_index,
)

_PI = math.pi

if TYPE_CHECKING:
    from robotlib.clock import Clock
    from robotlib.config import RobotConfig, Section
    from robotlib.runlog import RunLog


class SimBackend(Backend):
    """The simulator as a backend; ``settings`` default to the config's ``sim:`` section."""

    simulated = True

    def __init__(
        self, config: RobotConfig, clock: Clock, *, settings: SimSettings | None = None
    ) -> None:
        super().__init__(config, clock)
        self.settings = settings = settings or read_settings(config)
        start_time = clock.now()
        self._start_time = start_time
        self.plant = build_plant(settings, config, time=start_time)
        self.trace: list[tuple[float, float, float, float]] = []
        self._trace_enabled = settings.trace
        roles = {name: role for role, name in config.drivebase.motors.items()}
        wheels = self.plant.wheel_names
        self._drive_motors: list[SimMotor] = [None] * len(wheels)  # type: ignore[list-item]  # every slot is filled below, one a wheel
        self._free_motors: list[SimMotor] = []
        self.encoders: dict[str, SimEncoder] = {}
        self.imus: dict[str, SimImu] = {}
        for device in config.devices.values():
            rng = random.Random(f"{settings.seed}:{device.name}")
            if device.type == "motor":
                role = roles.get(device.name)
                mounting = settings.motors.get(device.name) or MotorDeviceSettings(
                    role in MIRRORED_ROLES
                )
                mount = {"reversed": mounting.reversed, "ticks_per_rev": mounting.ticks_per_rev}
                if role is None:
                    motor = SimMotor(device.name, device.max_velocity, device.inverted, **mount)
                    motor.advance_to(start_time)
                    self._free_motors.append(motor)
                else:
                    index = wheels.index(role)
                    motor = SimMotor(
                        device.name,
                        device.max_velocity,
                        device.inverted,
                        plant=self.plant,
                        wheel=index,
                        **mount,
                    )
                    self._drive_motors[index] = motor
                self.hardware_map.add(motor)
            elif device.type == "encoder":
                encoder_settings = settings.encoders[device.name]
                encoder = SimEncoder(
                    device.name,
                    device.ticks_per_rev,
                    device.wheel_radius,
                    device.inverted,
                    mount=encoder_settings.mount,
                    reversed=encoder_settings.reversed,
                    slip=encoder_settings.slip,
                    noise=encoder_settings.noise,
                    rng=rng,
                )
                encoder.sample()
                self.encoders[device.name] = encoder
                self.hardware_map.add(encoder)
            else:
                imu_settings = settings.imus[device.name]
                imu = SimImu(device.name, **imu_settings.as_kwargs(), rng=rng)
                self.imus[device.name] = imu
                self.hardware_map.add(imu)
        self._physics = self.plant if isinstance(self.plant, PhysicsPlant) else None
        self._encoder_list = list(self.encoders.values())
        self._imu_list = list(self.imus.values())
        self._odometer = self.plant.odometer
        self._travel = self.plant.travel  # the odometer at the last read
        self._schedule = DisturbanceSchedule()
        for disturbance in settings.disturbances:
            self.add_disturbance(disturbance)
        self._sample_imus()

    @classmethod
    def check_config(cls, config: RobotConfig) -> None:
        """Read the ``sim:`` section and build its plant once: every mistake a ``ConfigError``."""
        build_plant(read_settings(config), config)

    @classmethod
    def check_section(cls, section: Section) -> None:
        """Check the ``sim:`` section by itself (``sim.settings.check_section``)."""
        check_section(section)

    @classmethod
    def from_preset(
        cls, config: RobotConfig, clock: Clock, preset: str, *, seed: int = 0, **overrides: Any
    ) -> SimBackend:
        """A backend running preset ``preset`` exactly (the config's top-level ``sim:`` section
        is not read); ``overrides`` as in ``sim.settings.preset_settings``."""
        return cls(config, clock, settings=preset_settings(preset, config, seed=seed, **overrides))

    # -- the loop -------------------------------------------------------------------------------
    def read(self) -> None:
        """Integrate up to ``clock.now()``, applying due disturbances, then sample the sensors."""
        now = self.clock.now()
        plant = self.plant
        if self._schedule.next_time <= now or self._free_motors:
            self.advance_to(now)
        elif now > plant.time:  # every loop's case: nothing else to step
            plant.advance_to(now)
        # The dead wheels roll the odometer's increment since the last read and are read
        # (``_roll_dead_wheels``, then each one sampled), in one call: every loop's case.
        x, y, theta = self._odometer
        x0, y0, theta0 = self._travel
        self._travel = (x, y, theta)
        dx, dy, dtheta = x - x0, y - y0, theta - theta0
        roll_and_sample_all(self._encoder_list, dx, dy, dtheta)
        # ``_sample_imus``, inline
        heading, rate = plant._theta, plant.yaw_rate if plant._pushes else plant._omega
        elapsed = plant.time - self._start_time
        for imu in self._imu_list:
            imu.sample(heading, rate, elapsed)
        if self._trace_enabled:
            self.trace.append((now, plant.x, plant.y, plant.wrapped_heading))

    def advance_to(self, t: float) -> None:
        """Integrate up to ``t`` (s), applying due disturbances, without a sensor reading (the
        ODrive emulator steps its motor controllers between the readings its frames carry; the
        dead wheels roll the travel at the next ``read``)."""
        schedule = self._schedule
        while schedule.next_time <= t:
            self._advance(max(schedule.next_time, self.plant.time))
            schedule.apply_due(self.plant.time, self)
        if t > self.plant.time:
            self.plant.advance_to(t)
        for motor in self._free_motors:
            motor.advance_to(t)

    def write(self) -> None:
        """Latch the commands now set on the drive motors into the plant (through its latency)."""
        # each motor's command as the plain (mode, value, coast) tuple it keeps, which a
        # WheelCommand is too: building one per motor a loop costs more than the rest of the write
        commands = []  # a plain loop: cheaper than map() with attrgetter for a few motors
        for motor in self._drive_motors:
            commands.append(motor._wheel_command)
        self.plant.set_wheel_commands(commands)

    def close(self) -> None:
        """Command zero power on every motor and stop the plant's wheels now; idempotent."""
        for motor in self.hardware_map.devices(SimMotor):
            motor.stop()
        self.plant.clear_commands()

    def _advance(self, t: float) -> None:
        """Integrate up to ``t`` (s) and roll the dead wheels (a disturbance's time)."""
        plant = self.plant
        if t > plant.time:
            plant.advance_to(t)
        self._roll_dead_wheels()
        for motor in self._free_motors:
            motor.advance_to(t)

    def _roll_dead_wheels(self) -> None:
        """Roll the dead wheels by the plant's odometer since they last rolled."""
        x, y, theta = self._odometer
        x0, y0, theta0 = self._travel
        self._travel = (x, y, theta)
        dx, dy, dtheta = x - x0, y - y0, theta - theta0
        if dx or dy or dtheta:
            for encoder in self._encoder_list:
                encoder.roll(dx, dy, dtheta)

    def _sample_imus(self) -> None:
        plant = self.plant
        # the heading and yaw_rate properties' fields (a push adds to the yaw rate)
        heading, rate = plant._theta, plant.yaw_rate if plant._pushes else plant._omega
        elapsed = plant.time - self._start_time
        for imu in self._imu_list:
            imu.sample(heading, rate, elapsed)

    # -- ground truth and placement -------------------------------------------------------------
    def ground_truth(self) -> Pose2d:
        """The robot's true field pose."""
        return self.plant.pose

    def log_values(self) -> Mapping[str, float]:
        """The true pose (``true_x``, ``true_y`` m, ``true_heading`` rad) and, on the physics
        plant, the battery's ``bus_voltage`` (V) under the motors' load."""
        plant = self.plant  # its fields, not its properties: the runner logs them every loop
        theta = plant._theta
        if not -_PI < theta <= _PI:  # wrap_angle returns an angle in (-pi, pi] as it is
            theta = wrap_angle(theta)
        values = {"true_x": plant._x, "true_y": plant._y, "true_heading": theta}
        if self._physics is not None:
            values["bus_voltage"] = self._physics.bus_voltage
        return values

    def log_units(self) -> Mapping[str, str]:
        return {"true_x": "m", "true_y": "m", "true_heading": "rad", "bus_voltage": "V"}

    def run_info(self) -> Mapping[str, object]:
        """The plant, the seed of the sensors' noise and the robot's footprint (length, width in
        m, for the live view), for ``run.json``."""
        settings = self.settings
        return {
            "plant": settings.plant,
            "seed": settings.seed,
            "footprint_m": [settings.robot_length, settings.robot_width],
        }

    def set_pose(self, pose: Pose2d) -> None:
        """Teleport the robot to ``pose`` keeping its velocity; dead wheels do not see it."""
        self.plant.set_pose(pose)

    def reset(self, pose: Pose2d | None = None) -> None:
        """Place the robot at rest at ``pose`` (default the origin)."""
        self.plant.reset(pose)

    def plot(
        self,
        log: RunLog,
        path: Sequence[Translation2d],
        out: Path,
        *,
        opmode: str | None = None,
        via: str | None = None,
    ) -> Path | None:
        """Draw the planned ``path``, the paths commands followed (``log.plot_items``), the true
        trajectory with time marks and the odometry's estimate (columns ``time``, ``true_*`` and
        ``est_*`` of the run log) to ``out`` (PNG, or SVG for an ``.svg`` name), titled with the
        ``opmode``, the robot, ``via`` (how the robot was driven, e.g. emulated ODrives), the
        plant and the end error; beside it ``timeseries`` with the same suffix
        (``sim.timeseries_plot``). None when matplotlib is missing."""
        if importlib.util.find_spec("matplotlib") is None:
            sys.stderr.write(
                "plot skipped: matplotlib is not installed (pip install robotlib[plot])\n"
            )
            return None
        from sim.plot import plot_run
        from sim.timeseries_plot import plot_timeseries

        def rows(prefix: str) -> list[tuple[float, float, float, float]]:
            """(time, x, y, heading) of each logged row with a ``prefix`` pose."""
            if not log.has_columns("time", f"{prefix}_x", f"{prefix}_y", f"{prefix}_heading"):
                return []
            columns = (
                log.column(c) for c in ("time", f"{prefix}_x", f"{prefix}_y", f"{prefix}_heading")
            )
            return [row for row in zip(*columns, strict=True) if not math.isnan(row[1])]

        settings = self.settings
        true = rows("true")
        robot = ", ".join(filter(None, (self.config.name, via, f"{settings.plant} plant")))
        title = f"{opmode} on {robot}" if opmode else robot
        drawn = plot_run(
            [(p.x, p.y) for p in path] or None,
            [row[1:] for row in true],
            [row[1:] for row in rows("est")],
            out,
            robot_length=settings.robot_length,
            robot_width=settings.robot_width,
            title=title,
            times=[row[0] for row in true],
            planned=[item for item in log.plot_items if isinstance(item, PlannedPath)],
            path_finished=_path_finished(log),
        )
        if log.has_columns("time"):
            names = [name for name in log.columns if name == "time" or "_" in name]
            plot_timeseries(
                {name: [row.get(name) for row in log.rows] for name in names},
                out.with_name(f"timeseries{out.suffix}"),
                title=title,
            )
        return drawn

    # -- disturbances ---------------------------------------------------------------------------
    def add_disturbance(self, disturbance: Disturbance) -> None:
        """Schedule a ``Shove``, ``Kidnap``, ``GripLoss`` or ``DeadWheelLift`` (times on this
        backend's clock); an unknown wheel or encoder is a ``ConfigError`` naming it."""
        if isinstance(disturbance, GripLoss):
            wheel_index(self.config, disturbance.wheel)
        elif isinstance(disturbance, DeadWheelLift):
            self._encoder(disturbance.encoder)
        self._schedule.add(disturbance)

    def _encoder(self, name: str) -> SimEncoder:
        encoder = self.encoders.get(name)
        if encoder is None:
            known = ", ".join(self.encoders) or "(none)"
            raise ConfigError(f"unknown dead-wheel encoder {name!r}; known: {known}")
        return encoder

    def shove(self, dx: float, dy: float, dheading: float, duration: float) -> None:
        """Start pushing the robot by (dx, dy) m, field frame, and dheading rad over ``duration``
        s, now; the dead wheels see it (``sim.disturbances.Shove``)."""
        self.plant.push(dx, dy, dheading, duration=duration)

    def kidnap(self, dx: float, dy: float, dheading: float) -> None:
        """Teleport the true pose by (dx, dy) m, field frame, and dheading rad, now, unseen."""
        self.plant.kidnap(dx, dy, dheading)

    def set_wheel_grip(self, wheel: str, gripping: bool) -> None:
        """Make drive wheel ``wheel`` (role or motor name) lose or regain grip, now."""
        self.plant.set_grip(wheel_index(self.config, wheel), gripping)

    def set_dead_wheel_lifted(self, encoder: str, lifted: bool) -> None:
        """Lift dead wheel ``encoder`` off the floor (it stops measuring) or put it back, now."""
        self._encoder(encoder).lifted = lifted


def _path_finished(log: RunLog) -> float | None:
    """The time (s) the last followed path finished (its ``path_status`` turned FINISHED,
    TIMED_OUT or LOST), or None."""
    finished, previous = None, None
    for row in log.rows:
        status = row.get("path_status")
        if status in ("FINISHED", "TIMED_OUT", "LOST") and status != previous:
            finished = row.get("time")
        previous = status
    return None if finished is None else float(finished)
