"""``Plant``: the interface every simulated chassis meets, and the state they all share.

Frames and units: the true ``pose`` is in the field frame (m, m, rad; heading CCW from +x,
wrapped to (-pi, pi]); ``velocity`` is robot-frame ``ChassisSpeeds`` (m/s, m/s, rad/s). Wheels are
listed in the order of ``WheelJacobian.wheels``; a wheel's angle (rad) and angular velocity (rad/s)
are positive when it rolls the robot forward.

Commands: ``set_wheel_commands`` takes one ``WheelCommand`` per wheel, as the control loop writes
them (or the same three values as a plain ``(mode, value, coast)`` tuple, as the sim backend
hands on its motors' commands). They take effect after ``latency_loops`` further calls (the
realistic plants' "one loop of latency") and hold until replaced. ``advance_to(t)`` integrates
the chassis up to time ``t`` (s).

``travel`` is the robot-frame odometer: the time integrals of (vx, vy, omega) since construction
(m, m, rad). Simulated dead wheels read their rolled distance off it, so a teleport (``set_pose``,
``kidnap``) moves the robot without rolling them, while a ``push`` (another robot shoving this one)
runs the odometer and drags the gripping drive wheels.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections import deque
from collections.abc import Sequence
from typing import NamedTuple

from robotlib.errors import InputError
from robotlib.geometry import ChassisSpeeds, Pose2d, Rotation2d, wrap_angle
from robotlib.hardware.devices import ControlMode
from sim.plants.kinematics import WheelJacobian

_SERIES = 1e-6
#: Read once: ``math.sin`` is a global and an attribute read a call; ``_move`` runs every loop.
_sin, _cos = math.sin, math.cos
_TWO_PI = 2.0 * math.pi


class _Push:
    """A push in progress: field-frame offset (m, m, rad) spread over [start, start + duration]
    with speed ``(1 - cos(2 pi s)) / duration`` at ``s`` = elapsed / duration."""

    __slots__ = ("start", "end", "duration", "dx", "dy", "dheading", "done")

    def __init__(self, start: float, duration: float, dx: float, dy: float, dheading: float):
        self.start, self.end, self.duration = start, start + duration, duration
        self.dx, self.dy, self.dheading = dx, dy, dheading
        self.done = 0.0  # fraction applied so far

    def fraction(self, t: float) -> float:
        """Fraction of the push done by time ``t``."""
        if t >= self.end:
            return 1.0
        s = (t - self.start) / self.duration
        return s - math.sin(_TWO_PI * s) / _TWO_PI if s > 0.0 else 0.0

    def rate(self, t: float) -> float:
        """d(fraction)/dt at ``t`` (1/s)."""
        s = (t - self.start) / self.duration
        return (1.0 - math.cos(_TWO_PI * s)) / self.duration if 0.0 < s < 1.0 else 0.0


class WheelCommand(NamedTuple):
    """What one drive wheel is asked for: a duty cycle in [-1, 1] (``ControlMode.POWER``) or a
    wheel speed in rad/s (``ControlMode.VELOCITY``), signed so that positive rolls forward.
    ``coast``: at zero power the windings are left open (``ZeroPowerBehavior.FLOAT``) instead of
    shorted (``BRAKE``): the wheel coasts instead of braking."""

    mode: ControlMode
    value: float
    coast: bool = False


STOP = WheelCommand(ControlMode.POWER, 0.0)


class Plant(ABC):
    """A simulated drivebase: wheel commands in, true chassis motion out.

    ``max_velocities`` (rad/s, one per wheel) is the wheel speed a full-power command reaches;
    ``wheel_radius`` in m; ``latency_loops`` whole loops of command delay.
    """

    def __init__(
        self,
        jacobian: WheelJacobian,
        wheel_radius: float,
        max_velocities: Sequence[float],
        *,
        latency_loops: int = 0,
        start: Pose2d | None = None,
        time: float = 0.0,
    ) -> None:
        if len(max_velocities) != len(jacobian.wheels):
            raise InputError(
                f"{len(jacobian.wheels)} wheels need {len(jacobian.wheels)} max velocities, "
                f"got {len(max_velocities)}"
            )
        if latency_loops < 0:
            raise InputError(f"latency_loops must be >= 0, got {latency_loops}")
        self.jacobian = jacobian
        self.wheel_names = jacobian.wheels
        self.wheel_radius = float(wheel_radius)
        self.max_velocities = tuple(float(v) for v in max_velocities)
        self.latency_loops = latency_loops
        self.time = float(time)
        n = len(self.wheel_names)
        self._n = n
        self._delay: deque[tuple[WheelCommand, ...]] = deque([(STOP,) * n] * latency_loops)
        #: The commands in effect, as they were latched (``WheelCommand`` or plain tuples).
        self.commands: tuple[WheelCommand, ...] = (STOP,) * n
        self.gripping: list[bool] = [True] * n
        self._wheel_angles: list[float] = [0.0] * n
        self._wheel_velocities: list[float] = [0.0] * n
        self._travel = [0.0, 0.0, 0.0]
        #: ``travel``'s live list, updated in place (read-only): the backend reads it each loop.
        self.odometer: Sequence[float] = self._travel
        self._x = self._y = self._theta = 0.0
        self._vx = self._vy = self._omega = 0.0
        self._pushes: list[_Push] = []
        #: Whether the wheel speeds, the wheel angles lag the state (``_sync_speeds``,
        #: ``_sync_angles`` catch up): a lazy subclass sets them when its state moves on.
        self._speeds_stale = self._angles_stale = False
        self.set_pose(start or Pose2d())

    # -- commands -------------------------------------------------------------------------------
    def set_wheel_commands(self, commands: Sequence[WheelCommand]) -> None:
        """Latch one command per wheel, written by the control loop; applies after the latency."""
        if len(commands) != self._n:
            raise InputError(f"expected {self._n} wheel commands, got {len(commands)}")
        commands = tuple(commands)
        if self.latency_loops:
            self._delay.append(commands)
            commands = self._delay.popleft()
        self.commands = commands
        self._apply_commands(commands)

    def clear_commands(self) -> None:
        """Stop every wheel now, dropping commands still in the latency buffer."""
        stop = (STOP,) * self._n
        self._delay = deque([stop] * self.latency_loops)
        self.commands = stop
        self._apply_commands(stop)

    # -- time -----------------------------------------------------------------------------------
    def advance_to(self, t: float) -> None:
        """Integrate the motion up to time ``t`` (s); an earlier ``t`` is an error."""
        dt = t - self.time
        if dt < -1e-12:
            raise InputError(f"plant cannot go back in time from {self.time} to {t}")
        while self._pushes:
            # Split at each push's end so that it ends exactly.
            end = min(t, min(push.end for push in self._pushes))
            if end > self.time:
                self._integrate(end - self.time)
                self.time = end
            self._apply_pushes(end)
            if end >= t:
                return
        if t > self.time:
            self._integrate(t - self.time)
            self.time = t

    def _apply_pushes(self, t: float) -> None:
        """Move the robot by the pushes' progress up to ``t``; finished pushes are dropped."""
        fx = fy = dtheta = 0.0
        for push in self._pushes:
            done = push.fraction(t)
            part = done - push.done
            push.done = done
            fx += part * push.dx
            fy += part * push.dy
            dtheta += part * push.dheading
        self._pushes = [push for push in self._pushes if push.done < 1.0]
        if fx or fy or dtheta:
            # The field offset seen from the robot at the increment's mean heading.
            mid = self._theta + 0.5 * dtheta
            c, s = math.cos(mid), math.sin(mid)
            dx, dy = c * fx + s * fy, c * fy - s * fx
            travel = self._travel
            travel[0] += dx
            travel[1] += dy
            travel[2] += dtheta
            self._x += fx
            self._y += fy
            self._theta += dtheta
            self._dragged(dx, dy, dtheta)

    def _push_twist(self) -> tuple[float, float, float]:
        """Robot-frame velocity (m/s, m/s, rad/s) the pushes in progress add now."""
        fx = fy = omega = 0.0
        for push in self._pushes:
            rate = push.rate(self.time)
            fx += rate * push.dx
            fy += rate * push.dy
            omega += rate * push.dheading
        c, s = math.cos(self._theta), math.sin(self._theta)
        return c * fx + s * fy, c * fy - s * fx, omega

    def step(self, dt: float) -> None:
        """Integrate ``dt`` seconds of motion."""
        self.advance_to(self.time + dt)

    # -- state ----------------------------------------------------------------------------------
    @property
    def pose(self) -> Pose2d:
        """True field pose."""
        return Pose2d(self._x, self._y, Rotation2d(self._theta))  # theta is not wrapped

    @property
    def x(self) -> float:
        """True field x (m)."""
        return self._x

    @property
    def y(self) -> float:
        """True field y (m)."""
        return self._y

    @property
    def yaw_rate(self) -> float:
        """True angular velocity (rad/s, CCW), a push's included."""
        if self._pushes:
            return self._omega + self._push_twist()[2]
        return self._omega

    @property
    def heading(self) -> float:
        """True heading, unwrapped (rad, CCW); what a perfect gyro integrates."""
        return self._theta

    @property
    def velocity(self) -> ChassisSpeeds:
        """True robot-frame velocity, a push's included."""
        if self._pushes:
            px, py, pw = self._push_twist()
            return ChassisSpeeds(self._vx + px, self._vy + py, self._omega + pw)
        return ChassisSpeeds(self._vx, self._vy, self._omega)

    @property
    def wheel_angles(self) -> list[float]:
        """Each drive wheel's angle (rad, positive rolling forward), in ``wheel_names`` order;
        read-only."""
        if self._angles_stale:
            self._sync_angles()
        return self._wheel_angles

    def wheel_angle(self, wheel: int) -> float:
        """``wheel_angles[wheel]`` (rad), in one call: a motor's encoder reads it every loop."""
        if self._angles_stale:
            self._sync_angles()
        return self._wheel_angles[wheel]

    def wheel_velocity(self, wheel: int) -> float:
        """``wheel_velocities[wheel]`` (rad/s), in one call: a motor's encoder reads it every
        loop."""
        if self._pushes:
            return self.wheel_velocities[wheel]
        if self._speeds_stale:
            self._sync_speeds()
        return self._wheel_velocities[wheel]

    @property
    def wheel_velocities(self) -> list[float]:
        """Each drive wheel's angular velocity (rad/s), a push's drag on the gripping wheels
        included; read-only."""
        if self._speeds_stale:
            self._sync_speeds()
        if self._pushes:
            px, py, pw = self._push_twist()
            inv_r = 1.0 / self.wheel_radius
            return [
                speed + (jx * px + jy * py + jw * pw) * inv_r if grip else speed
                for speed, grip, (jx, jy, jw) in zip(
                    self._wheel_velocities, self.gripping, self.jacobian.rows, strict=True
                )
            ]
        return self._wheel_velocities

    def _sync_speeds(self) -> None:  # noqa: B027 (a hook: plants that keep them current skip it)
        """Bring ``_wheel_velocities`` up to date and clear ``_speeds_stale`` (lazy subclasses)."""

    def _sync_angles(self) -> None:  # noqa: B027 (a hook: plants that keep them current skip it)
        """Bring ``_wheel_angles`` up to date and clear ``_angles_stale`` (lazy subclasses)."""

    @property
    def travel(self) -> tuple[float, float, float]:
        """Robot-frame odometer: integrals of vx, vy (m) and omega (rad) since construction."""
        return self._travel[0], self._travel[1], self._travel[2]

    def set_pose(self, pose: Pose2d) -> None:
        """Teleport to ``pose`` keeping the robot-frame velocity; dead wheels do not roll."""
        self._x, self._y = pose.x, pose.y
        self._theta = pose.heading

    def reset(self, pose: Pose2d | None = None) -> None:
        """Place the robot at rest at ``pose`` (default the origin), wheels stopped."""
        self.set_pose(pose or Pose2d())
        self._vx = self._vy = self._omega = 0.0
        self._wheel_velocities[:] = [0.0] * self._n
        self._reset_dynamics()

    def set_velocity(self, speeds: ChassisSpeeds) -> None:
        """Set the true robot-frame velocity (a differential drive drops ``vy``); every wheel,
        gripping or not, is set turning with it."""
        vx, vy, omega = speeds
        if not self.jacobian.holonomic:
            vy = 0.0
        self._vx, self._vy, self._omega = float(vx), float(vy), float(omega)
        inv_r = 1.0 / self.wheel_radius
        speeds_now = [s * inv_r for s in self.jacobian.wheel_speeds(vx, vy, omega)]
        self._wheel_velocities[:] = speeds_now
        self._velocity_changed()

    def kidnap(self, dx: float = 0.0, dy: float = 0.0, dheading: float = 0.0) -> None:
        """Lift the robot and put it down (dx, dy) m away in the field frame, turned by
        ``dheading`` rad about its centre, instantly; velocity is kept and no wheel sees it."""
        self._x += dx
        self._y += dy
        self._theta += dheading

    def push(
        self, dx: float = 0.0, dy: float = 0.0, dheading: float = 0.0, *, duration: float
    ) -> None:
        """Start a push, now, that moves the robot by (dx, dy) m in the field frame and turns it
        by ``dheading`` rad about its centre over ``duration`` s (``sim.disturbances.Shove``).
        It adds to the robot's own motion, runs the odometer (dead wheels see it) and drags the
        gripping drive wheels; pushes may overlap."""
        if not (math.isfinite(duration) and duration > 0.0):
            raise InputError(f"push duration must be > 0 s, got {duration!r}")
        for name, value in (("dx", dx), ("dy", dy), ("dheading", dheading)):
            if not math.isfinite(value):
                raise InputError(f"push {name} must be finite, got {value!r}")
        self._pushes.append(_Push(self.time, duration, dx, dy, dheading))

    def set_grip(self, wheel: int, gripping: bool) -> None:
        """Make wheel ``wheel`` (index) lose or regain its grip on the floor."""
        if self.gripping[wheel] != gripping:
            self.gripping[wheel] = gripping
            self._grip_changed(wheel)

    @property
    def wrapped_heading(self) -> float:
        """True heading wrapped to (-pi, pi]."""
        return wrap_angle(self._theta)

    # -- for subclasses -------------------------------------------------------------------------
    def _move(self, dx: float, dy: float, dtheta: float) -> None:
        """Advance the pose by a constant twist (robot frame, m, m, rad): the SE(2) exponential;
        also runs the odometer.

        The exponential moves the robot by ``(dx, dy)`` turned to the mean heading of the step
        and shortened to the chord, ``sin(dtheta / 2) / (dtheta / 2)``: three sines and cosines.
        """
        travel = self._travel
        travel[0] += dx
        travel[1] += dy
        travel[2] += dtheta
        half = 0.5 * dtheta
        chord = 1.0 - half * half / 6.0 if -_SERIES < half < _SERIES else _sin(half) / half
        theta = self._theta
        mean = theta + half
        c = _cos(mean) * chord
        s = _sin(mean) * chord
        self._x += c * dx - s * dy
        self._y += s * dx + c * dy
        self._theta = theta + dtheta

    @abstractmethod
    def _integrate(self, dt: float) -> None:
        """Advance the state by ``dt`` > 0 seconds under the current commands."""

    @abstractmethod
    def _apply_commands(self, commands: tuple[WheelCommand, ...]) -> None:
        """Take ``commands`` into effect from now on."""

    @abstractmethod
    def _reset_dynamics(self) -> None:
        """Clear internal dynamic state (controller integrators and the like) at a ``reset``;
        subclasses set that state up in their own constructor."""

    @abstractmethod
    def _velocity_changed(self) -> None:
        """React to ``set_velocity`` (``wheel_velocities`` already hold the new wheel speeds)."""

    @abstractmethod
    def _grip_changed(self, wheel: int) -> None:
        """React to wheel ``wheel`` losing or regaining grip (``self.gripping``)."""

    @abstractmethod
    def _dragged(self, dx: float, dy: float, dtheta: float) -> None:
        """A push moved the robot by (dx, dy, dtheta) (robot frame; ``travel`` already holds
        it): turn the gripping drive wheels with it."""
