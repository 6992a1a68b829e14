"""A backend for tests of the runner and opmodes that needs no simulator."""

from __future__ import annotations

from robotlib.config import RobotConfig, robot_config_from_string
from robotlib.hardware import Backend, Encoder, Motor

ROBOT_YAML = """\
name: fake-robot
loop_period: 0.01
backend: fake
devices:
  left: {type: motor, max_velocity: 20.0}
  right: {type: motor, max_velocity: 20.0, inverted: true}
  odo_left: {type: encoder, ticks_per_rev: 2000, wheel_radius: 0.024}
  odo_right: {type: encoder, ticks_per_rev: 2000, wheel_radius: 0.024}
drivebase:
  type: differential
  track_width: 0.36
  wheel_radius: 0.048
  motors: {left: left, right: right}
odometry:
  type: differential
  left: odo_left
  right: odo_right
  track_width: 0.30
"""


def fake_config() -> RobotConfig:
    return robot_config_from_string(ROBOT_YAML, "fake.yaml")


class FakeMotor(Motor):
    """Remembers what it was told; its shaft turns at the commanded velocity."""

    def __init__(self, name: str, max_velocity: float, inverted: bool) -> None:
        super().__init__(name, max_velocity, inverted)
        self.raw_command = 0.0
        self.angle = 0.0

    def _apply_power(self, power: float) -> None:
        self.raw_command = power * self.max_velocity

    def _apply_velocity(self, velocity: float) -> None:
        self.raw_command = velocity

    def _raw_position(self) -> float:
        return self.angle

    def _raw_velocity(self) -> float:
        return self.raw_command


class FakeEncoder(Encoder):
    def __init__(self, name: str, ticks_per_rev: float, wheel_radius: float) -> None:
        super().__init__(name, ticks_per_rev, wheel_radius)
        self.count = 0

    def _raw_ticks(self) -> int:
        return self.count


class FakeBackend(Backend):
    """Simulated (runs on a SimClock), records every call in ``events`` (class-wide)."""

    simulated = True
    events: list[tuple[str, float]] = []
    instances: list[FakeBackend] = []

    def __init__(self, config: RobotConfig, clock) -> None:
        super().__init__(config, clock)
        for device in config.devices.values():
            if device.type == "motor":
                self.hardware_map.add(FakeMotor(device.name, device.max_velocity, device.inverted))
            elif device.type == "encoder":
                self.hardware_map.add(
                    FakeEncoder(device.name, device.ticks_per_rev, device.wheel_radius)
                )
        self.closed = False
        self.motor_commands_at_close: dict[str, float] = {}
        FakeBackend.instances.append(self)

    def read(self) -> None:
        FakeBackend.events.append(("read", self.clock.now()))

    def write(self) -> None:
        FakeBackend.events.append(("write", self.clock.now()))

    def close(self) -> None:
        for motor in self.hardware_map.devices(Motor):
            motor.stop()
            self.motor_commands_at_close[motor.name] = motor.raw_command
        self.closed = True
        FakeBackend.events.append(("close", self.clock.now()))

    def log_values(self):
        return {"true_x": self.clock.now(), "true_y": 0.0, "true_heading": 0.0}
