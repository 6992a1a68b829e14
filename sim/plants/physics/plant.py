"""``PhysicsPlant``: the chassis (``body``), its wheels' contact with the floor (``contact``) and
its motors and battery (``motors``), stepped together; see the package docstring."""

from __future__ import annotations

import math
from collections.abc import Sequence

from robotlib.errors import InputError
from robotlib.geometry import Pose2d
from sim.plants.kinematics import WheelJacobian
from sim.plants.motor_model import DcMotor, VelocityGains
from sim.plants.physics.body import Body
from sim.plants.physics.contact import WheelContact
from sim.plants.physics.exact import EXACT_MAX_STEP, ExactSteps, axis_parameters
from sim.plants.physics.motors import DriveMotors
from sim.plants.physics.parameters import PhysicsParameters, wheel_constants
from sim.plants.plant import Plant, WheelCommand

#: Longest sub-step (s). Each sub-step picks every motor's regime (linear velocity loop, voltage
#: saturation, current limit) from its start state; much longer sub-steps than the chassis time
#: constants (about 10 ms in rotation for an FTC robot) make that choice flip from one sub-step to
#: the next (chatter) instead of following the motion.
MAX_SUBSTEP = 0.005


class PhysicsPlant(Plant):
    """A force-level chassis model; ``motors`` and ``gains`` give one entry per wheel.

    ``exact_steps``: while all wheels roll and every velocity loop stays linear, step the chassis
    exactly (``sim.plants.physics.exact``, up to ``EXACT_MAX_STEP`` at a time) instead of in
    sub-steps of at most ``substep`` s. ``bus_voltage`` (V) is the battery's voltage under the
    present load.
    """

    def __init__(
        self,
        jacobian: WheelJacobian,
        wheel_radius: float,
        max_velocities: Sequence[float],
        parameters: PhysicsParameters,
        motors: Sequence[DcMotor],
        gains: Sequence[VelocityGains],
        *,
        substep: float = 0.002,
        exact_steps: bool = True,
        latency_loops: int = 0,
        start: Pose2d | None = None,
        time: float = 0.0,
    ) -> None:
        super().__init__(
            jacobian,
            wheel_radius,
            max_velocities,
            latency_loops=latency_loops,
            start=start,
            time=time,
        )
        if not (math.isfinite(substep) and 0.0 < substep <= MAX_SUBSTEP):
            raise InputError(f"substep must be > 0 and <= {MAX_SUBSTEP} s, got {substep!r}")
        if len(motors) != self._n or len(gains) != self._n:
            raise InputError(f"need {self._n} motors and gains, got {len(motors)}, {len(gains)}")
        p = parameters
        self.parameters = p
        self.motors = tuple(motors)
        self.gains = tuple(gains)
        self.substep = float(substep)
        self.bus_voltage = p.battery_voltage
        r = self.wheel_radius
        self._inv_r = 1.0 / r
        self._rows = jacobian.rows
        wheels = wheel_constants(jacobian.rows, p, motors, gains)
        body = Body(
            p.mass, p.moment_of_inertia, p.wheel_inertia, jacobian.rows, r, jacobian.holonomic
        )
        self._body = body
        self._drive = DriveMotors(wheels, p.battery_voltage, p.battery_resistance)
        self._contact = WheelContact(wheels, r, p.wheel_inertia, self.gripping)
        axes = axis_parameters(wheels, body, r) if exact_steps else None
        self._exact = None if axes is None else ExactSteps(axes, wheels, body, self._drive, r)
        self._rolling = self._contact.rolling
        self._free_speed = self._contact.free_speed
        self._angle_base = [0.0] * self._n
        self._speed = [0.0] * self._n  # each wheel's speed at a sub-step's start (rad/s)
        self._all_velocity = False

    @property
    def _isotropic(self) -> bool:
        """Whether the mass matrix is diagonal with equal x and y masses (the simple Coriolis
        rotation applies)."""
        return self._body.isotropic

    # -- Plant hooks ----------------------------------------------------------------------------
    def _apply_commands(self, commands: tuple[WheelCommand, ...]) -> None:
        targets = self._drive.apply(commands)
        self._all_velocity = targets is not None
        exact = self._exact
        if exact is not None:
            if targets is None:
                exact.forget()  # no exact steps until every command is a velocity command again
            else:
                exact.targets = targets

    def _forget_exact(self) -> None:
        if self._exact is not None:
            self._exact.forget()

    def _reset_dynamics(self) -> None:
        self._forget_exact()
        self._drive.reset()
        self._free_speed[:] = [0.0] * self._n
        self.bus_voltage = self.parameters.battery_voltage
        self._roll_gripping_wheels()

    def _velocity_changed(self) -> None:
        self._forget_exact()
        for i, grip in enumerate(self.gripping):
            if not grip:
                self._free_speed[i] = self._wheel_velocities[i]
        self._roll_gripping_wheels()

    def _roll_gripping_wheels(self) -> None:
        """Every gripping wheel rolls with the chassis from now (no slip)."""
        for i, grip in enumerate(self.gripping):
            if grip and not self._rolling[i]:
                self._set_rolling(i, True)
        self._speeds_stale = self._angles_stale = True

    def _dragged(self, dx: float, dy: float, dtheta: float) -> None:
        self._angles_stale = True  # rolling wheels' angles follow the odometer

    def _grip_changed(self, wheel: int) -> None:
        if not self.gripping[wheel]:
            if self._rolling[wheel]:
                self._set_rolling(wheel, False)
        elif not self._rolling[wheel]:
            self._engage(wheel)

    @property
    def slipping(self) -> list[bool]:
        """Per wheel: gripping the floor but slipping on it (its tread force at the traction
        limit); read-only."""
        return [g and not r for g, r in zip(self.gripping, self._rolling, strict=True)]

    def _sync_wheels(self) -> None:
        """Bring the public wheel angles and speeds up to date with the chassis state."""
        self._sync_speeds()
        self._sync_angles()

    def _sync_speeds(self) -> None:
        """Each rolling wheel's speed from the chassis velocity; the others' their own."""
        self._speeds_stale = False
        inv_r = self._inv_r
        vx, vy, w = self._vx * inv_r, self._vy * inv_r, self._omega * inv_r
        speeds, rolling = self._wheel_velocities, self._rolling
        for i, (jx, jy, jw) in enumerate(self._rows):
            speeds[i] = jx * vx + jy * vy + jw * w if rolling[i] else self._free_speed[i]

    def _sync_angles(self) -> None:
        """Each rolling wheel's angle from the odometer (the others keep their own)."""
        self._angles_stale = False
        inv_r = self._inv_r
        tx, ty, tw = self._travel
        tx, ty, tw = tx * inv_r, ty * inv_r, tw * inv_r
        angles, base, rolling = self._wheel_angles, self._angle_base, self._rolling
        for i, (jx, jy, jw) in enumerate(self._rows):
            if rolling[i]:
                angles[i] = base[i] + (jx * tx + jy * ty + jw * tw)

    # -- rolling and slipping -------------------------------------------------------------------
    def _set_rolling(self, wheel: int, rolling: bool) -> None:
        """Make ``wheel`` roll with the chassis or spin on its own, keeping its angle and (when
        it starts spinning on its own) its speed."""
        jx, jy, jw = self._rows[wheel]
        travel = self._travel
        inv_r = self._inv_r
        rolled = inv_r * (jx * travel[0] + jy * travel[1] + jw * travel[2])
        if rolling:
            self._angle_base[wheel] = self._wheel_angles[wheel] - rolled
        else:
            self._wheel_angles[wheel] = self._angle_base[wheel] + rolled
            self._free_speed[wheel] = inv_r * (jx * self._vx + jy * self._vy + jw * self._omega)
        self._rolling[wheel] = rolling
        self._forget_exact()
        self._body.set_rolling(self._rolling)
        self._sync_wheels()

    def _engage(self, wheel: int) -> None:
        """Plastic contact: chassis and the spinning ``wheel`` share momentum, then roll
        together."""
        jx, jy, jw = self._rows[wheel]
        momentum = self._body.momentum((self._vx, self._vy, self._omega))
        spin = self.parameters.wheel_inertia * self._inv_r * self._free_speed[wheel]
        momentum[0] += spin * jx
        momentum[1] += spin * jy
        momentum[2] += spin * jw
        self._set_rolling(wheel, True)
        self._vx, self._vy, self._omega = self._body.velocity_of(momentum)
        self._sync_wheels()

    # -- energy ---------------------------------------------------------------------------------
    def kinetic_energy(self) -> float:
        """Kinetic energy of the chassis, rolling wheels and free-spinning wheels (J)."""
        energy = self._body.kinetic_energy(self._vx, self._vy, self._omega)
        iw = self.parameters.wheel_inertia
        for rolling, speed in zip(self._rolling, self._free_speed, strict=True):
            if not rolling:
                energy += 0.5 * iw * speed * speed
        return energy

    # -- integration ----------------------------------------------------------------------------
    def advance_to(self, t: float) -> None:
        h = t - self.time
        # A control loop's step (every wheel rolling under its velocity loop, no push in
        # progress) goes straight to its exact step, past ``Plant.advance_to``'s calls.
        if (
            0.0 < h <= EXACT_MAX_STEP
            and self._all_velocity
            and not self._pushes
            and self._body.all_rolling
            and self._exact is not None
        ):
            if not self._exact_step(h):
                self._substeps(h)
            self.time = t
        else:
            super().advance_to(t)

    def _integrate(self, dt: float) -> None:
        exact = self._exact
        if exact is None or not (self._body.all_rolling and self._all_velocity):
            self._substeps(dt)
        elif dt <= EXACT_MAX_STEP:  # every control loop's case: one exact step
            if not self._exact_step(dt):
                self._substeps(dt)
        else:
            # Exact steps while the loops stay linear; sub-steps for the steps where they do not.
            steps = math.ceil(dt / EXACT_MAX_STEP - 1e-9)
            h = dt / steps
            for _ in range(steps):
                if not self._exact_step(h):
                    self._substeps(h)

    def _exact_step(self, h: float) -> bool:
        """One exact step of ``h`` s, or False (state untouched) outside the common case. Every
        wheel rolls: their speeds are the step's end speeds; their angles are brought up to
        date when read."""
        assert self._exact is not None
        end = self._exact.step(h, self._vx, self._vy, self._omega, self.bus_voltage)
        if end is None:
            return False
        self._vx, self._vy, self._omega, dx, dy, dtheta, self.bus_voltage, speeds = end
        self._move(dx, dy, dtheta)
        self._wheel_velocities[:] = speeds
        self._speeds_stale = False
        self._angles_stale = True
        return True

    def _substeps(self, dt: float) -> None:
        self._forget_exact()
        steps = max(1, math.ceil(dt / self.substep - 1e-9))
        h = dt / steps
        for _ in range(steps):
            self._substep(h)
        self._speeds_stale = self._angles_stale = True  # brought up to date when read

    def _substep(self, h: float) -> None:
        """One sub-step: each motor's torque line from its regime at the start; the Coriolis
        rotation, then backward Euler on the torque lines (stable at any step, never adds
        energy; a wheel whose tread force would exceed its traction is released and the solve
        redone); the rolling resistance; the wheels that spin on their own."""
        body, contact, drive = self._body, self._contact, self._drive
        v0 = (self._vx, self._vy, self._omega)
        v = body.coriolis(h, *v0) if v0[2] != 0.0 and body.holonomic else v0
        contact.wheel_speeds(v0, self._speed)
        self.bus_voltage = drive.torque_lines(h, self._speed, self.bus_voltage)
        contact.tread_forces(v0, self._speed)
        v1 = self._solve(h, v)
        while (wheel := contact.overdriven_wheel(h, v0, v1, drive.a, drive.c)) >= 0:
            self._set_rolling(wheel, False)
            v1 = self._solve(h, v)
        v1 = contact.rolling_resistance(h, v1, body.responses)
        self._vx, self._vy, self._omega = v1
        half_h = 0.5 * h
        self._move((v0[0] + v1[0]) * half_h, (v0[1] + v1[1]) * half_h, (v0[2] + v1[2]) * half_h)
        for wheel in contact.spin_free_wheels(h, v1, drive.a, drive.c, self._wheel_angles):
            self._engage(wheel)

    def _solve(self, h: float, v: tuple[float, float, float]) -> tuple[float, float, float]:
        """The end velocity of a sub-step of ``h`` s from ``v`` (after the Coriolis rotation):
        the rolling wheels' torque lines and the others' tread forces."""
        forces = self._contact.forces(self._drive.a)
        return self._body.implicit_solve(h, v, forces, self._rolling, self._drive.c)
