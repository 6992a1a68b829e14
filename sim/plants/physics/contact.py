"""Wheel-ground contact: rolling resistance, traction and slip, each wheel carrying ``m g / n``.

A wheel's tread force ``f`` (N, along its rolling direction) pushes the chassis with the
generalised force ``J_i^T f``: at the wheel, the force ``f (jx, jy)``. For a plain wheel that is
``f`` along its tread; a mecanum wheel touches the floor through a roller that turns freely about
its axis, so its contact can only push along that axis, ``(jx, jy)`` (45 degrees with ideal
rollers, steeper with the lateral efficiency's ``jy / efficiency``), with ``|(jx, jy)|`` times
``f``.

- **Rolling resistance** ``rolling_friction * m g / n`` against the contact's motion ``s_i``
  (Coulomb): it can stop the robot but never reverse it, and holds it at rest.
- **Traction**: the contact's force is at most ``mu m g / n`` (``mu`` the friction coefficient,
  ``traction``), so the tread force ``(tau - I_w dw/dt) / r`` at most that over ``|(jx, jy)|``
  (``WheelConstants.traction``). Beyond it the wheel **slips**: it leaves the mass matrix, spins
  on its own under its motor, and its contact slides along the roller's axis and pushes the
  chassis with ``mu m g / n`` against the slide; when the slip ends, wheel and chassis share
  momentum (a plastic contact) and it rolls again. A wheel that loses grip altogether
  (``Plant.set_grip``) spins with no tread force.
"""

from __future__ import annotations

from collections.abc import Sequence

from sim.plants.physics.parameters import WheelConstants

#: Most Gauss-Seidel sweeps of the rolling-resistance projection per sub-step.
MAX_SWEEPS = 30

Velocity = tuple[float, float, float]


class WheelContact:
    """The drive wheels' contacts with the floor; ``gripping`` is the plant's list (shared).

    Per wheel (lists, wheel order): ``rolling`` (with the chassis, no slip), and for a wheel
    that does not roll its ``free_speed`` (rad/s), ``slip_sign`` (+1 when its tread moves faster
    forward than its contact) and ``tread`` force (N, along its rolling direction).
    """

    def __init__(
        self,
        wheels: Sequence[WheelConstants],
        wheel_radius: float,
        wheel_inertia: float,
        gripping: list[bool],
    ) -> None:
        self.wheels = tuple(wheels)
        #: Each wheel's Jacobian row (unpacked in the loops: a NamedTuple's fields are slow reads).
        self.rows = tuple((wheel.jx, wheel.jy, wheel.jw) for wheel in self.wheels)
        self.wheel_radius = wheel_radius
        self.inv_r = 1.0 / wheel_radius
        self.wheel_inertia = wheel_inertia
        self.gripping = gripping
        self.friction = any(wheel.rolling_resistance > 0.0 for wheel in self.wheels)
        n = len(self.wheels)
        self.rolling = [True] * n
        self.free_speed = [0.0] * n
        self.slip_sign = [1.0] * n
        self.tread = [0.0] * n
        self._sweep_step = -1.0  # the sub-step ``_sweep`` is for, with the responses it read
        self._sweep_responses: Sequence[tuple[float, float, float, float]] = ()
        self._sweep: tuple[list[float], float, list[tuple[float, ...]]] = ([], 0.0, [])

    def wheel_speeds(self, v: Velocity, speeds: list[float]) -> None:
        """Fill ``speeds`` with each wheel's speed (rad/s) at chassis velocity ``v``: a rolling
        wheel's from the chassis, another's its own."""
        vx, vy, w = v
        inv_r = self.inv_r
        rolling = self.rolling
        for i, (jx, jy, jw) in enumerate(self.rows):
            speeds[i] = (jx * vx + jy * vy + jw * w) * inv_r if rolling[i] else self.free_speed[i]

    def tread_forces(self, v: Velocity, speeds: Sequence[float]) -> None:
        """The tread force of each wheel that does not roll, at chassis velocity ``v`` and wheel
        ``speeds``: its traction in the direction of its slip (none for a wheel off the floor),
        the slip's direction kept while tread and contact move together."""
        vx, vy, w = v
        for i, wheel in enumerate(self.wheels):
            if self.rolling[i] or not self.gripping[i]:
                self.tread[i] = 0.0
            else:
                jx, jy, jw = self.rows[i]
                contact = jx * vx + jy * vy + jw * w
                slip = self.wheel_radius * speeds[i] - contact
                if slip:
                    self.slip_sign[i] = 1.0 if slip > 0.0 else -1.0
                self.tread[i] = wheel.traction * self.slip_sign[i]

    def forces(self, torques: Sequence[float]) -> Velocity:
        """The generalised force on the chassis (N, N, N m): each rolling wheel's torque
        ``torques[i]`` (N m) through its radius, each other wheel's tread force."""
        inv_r = self.inv_r
        rolling, tread = self.rolling, self.tread
        fx = fy = fw = 0.0
        for i, (jx, jy, jw) in enumerate(self.rows):
            force = torques[i] * inv_r if rolling[i] else tread[i]
            fx += jx * force
            fy += jy * force
            fw += jw * force
        return fx, fy, fw

    def overdriven_wheel(
        self, h: float, v0: Velocity, v1: Velocity, a: Sequence[float], c: Sequence[float]
    ) -> int:
        """The rolling wheel whose tread force ``(tau - I_w dw/dt) / r`` over the sub-step of
        ``h`` s from ``v0`` to ``v1`` under its motor's torque line ``a - c * speed`` most exceeds
        its traction (its slip direction and tread force set), or -1."""
        inv_r = self.inv_r
        iw_h = self.wheel_inertia / h
        worst, index = 1.0 + 1e-12, -1
        vx0, vy0, w0 = v0
        vx1, vy1, w1 = v1
        for i, ((jx, jy, jw), wheel) in enumerate(zip(self.rows, self.wheels, strict=True)):
            if not self.rolling[i]:
                continue
            s0 = jx * vx0 + jy * vy0 + jw * w0
            s1 = jx * vx1 + jy * vy1 + jw * w1
            force = (a[i] - c[i] * s1 * inv_r - iw_h * (s1 - s0) * inv_r) * inv_r
            ratio = abs(force) / wheel.traction
            if ratio > worst:
                worst, index = ratio, i
                self.slip_sign[i] = 1.0 if force > 0.0 else -1.0
        if index >= 0:
            self.tread[index] = self.wheels[index].traction * self.slip_sign[index]
        return index

    def rolling_resistance(
        self, h: float, v: Velocity, responses: Sequence[tuple[float, float, float, float]]
    ) -> Velocity:
        """Apply each wheel's rolling-resistance impulse (at most ``h F_i``, against its contact's
        motion) by projected Gauss-Seidel, with each wheel's ``responses`` (``Body.responses``):
        the velocity of least kinetic-energy change in which every wheel's friction either is
        at its limit against the motion or holds its contact still. A wheel may stop but not
        reverse; when every contact holds, the robot is at rest."""
        if not self.friction:
            return v
        vx, vy, w = v
        if h != self._sweep_step or responses is not self._sweep_responses:
            self._sweeps_for(h, responses)
        limits, tolerance, terms = self._sweep
        impulses = [0.0] * len(limits)
        for _ in range(MAX_SWEEPS):
            settled = True
            for i, jx, jy, jw, wx, wy, ww, stop, limit in terms:
                old = impulses[i]
                new = old - (jx * vx + jy * vy + jw * w) * stop
                if new > limit:
                    new = limit
                elif new < -limit:
                    new = -limit
                delta = new - old
                if delta:
                    impulses[i] = new
                    vx += wx * delta
                    vy += wy * delta
                    w += ww * delta
                    if delta > tolerance or delta < -tolerance:
                        settled = False
            if settled:
                break
        for impulse, limit in zip(impulses, limits, strict=True):
            if impulse == limit or impulse == -limit:
                return vx, vy, w
        return 0.0, 0.0, 0.0  # every contact holds: at rest

    def _sweeps_for(self, h: float, responses: Sequence[tuple[float, float, float, float]]) -> None:
        """What each sweep of ``rolling_resistance`` reads over a sub-step of ``h`` s, kept while
        ``h`` and ``responses`` stay (every sub-step of a control loop): each wheel's impulse
        limit, the settling tolerance and per wheel its row, its response and its limit."""
        limits = [h * wheel.rolling_resistance for wheel in self.wheels]
        terms = [
            (i, jx, jy, jw, wx, wy, ww, stop, limit)
            for i, ((jx, jy, jw), (wx, wy, ww, stop), limit) in enumerate(
                zip(self.rows, responses, limits, strict=True)
            )
        ]
        self._sweep_step, self._sweep_responses = h, responses
        self._sweep = (limits, 1e-12 * min(limits), terms)

    def spin_free_wheels(
        self, h: float, v: Velocity, a: Sequence[float], c: Sequence[float], angles: list[float]
    ) -> list[int]:
        """Step each wheel that does not roll over ``h`` s (backward Euler on its motor's torque
        line, less its tread force's moment; its angle in ``angles``), at the chassis' end
        velocity ``v``; the gripping wheels whose slip ends there (to roll again)."""
        iw = self.wheel_inertia
        r = self.wheel_radius
        vx, vy, w = v
        ending = []
        for i, (jx, jy, jw) in enumerate(self.rows):
            if self.rolling[i]:
                continue
            speed = (iw * self.free_speed[i] + h * (a[i] - r * self.tread[i])) / (iw + h * c[i])
            self.free_speed[i] = speed
            angles[i] += h * speed
            if self.gripping[i]:
                slip = r * speed - (jx * vx + jy * vy + jw * w)
                if slip * self.slip_sign[i] <= 0.0:
                    ending.append(i)
        return ending
