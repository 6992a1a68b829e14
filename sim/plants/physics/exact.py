"""Exact steps of the whole chassis in the common case: every wheel rolling, every motor under
velocity control within its linear range and its traction, no wheel speed crossing zero.

Then each chassis axis is a linear system with constant input (``sim.plants.physics.exact_axis``)
and one step per control loop is exact but for the Coriolis and friction terms, held over the
step: the Coriolis rotation is taken first (``Body.coriolis``); the rolling resistance is each
wheel's at its sign at the start, and a wheel whose rolling speed reverses within the step has
its friction switch at the (linearly interpolated) crossing, and the step is taken again with
that. A step that leaves the common case is refused, state untouched, for the sub-steps.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import astuple
from math import sqrt

from sim.plants.physics.body import Body
from sim.plants.physics.exact_axis import AxisCoefficients, axis_coefficients
from sim.plants.physics.motors import DriveMotors
from sim.plants.physics.parameters import WheelConstants

#: Longest exact step (s); the steps only approximate the Coriolis and friction terms.
EXACT_MAX_STEP = 0.02

Vector = tuple[float, float, float]


#: The start of an exact step: each wheel's speed (rad/s), the wheels rolling forward (bit ``i``
#: set for wheel ``i``: the ``friction_table`` index) and the loops' integrators summed through
#: J^T.
_ExactStart = tuple[list[float], int, Vector]

#: The end of an exact step: the chassis velocity (m/s, m/s, rad/s), its travel over the step
#: (robot frame, m, m, rad), the bus voltage (V) under the motors' load and each wheel's speed
#: (rad/s). A plain tuple: one is made every control loop.
ExactEnd = tuple[float, float, float, float, float, float, float, list[float]]


def _friction_of(resistances: Sequence[Vector], pattern: int) -> Vector:
    """The rolling resistance as a chassis acceleration when wheel ``i`` rolls forward if bit
    ``i`` of ``pattern`` is set and backward if not (each wheel's ``resistances`` entry is
    against forward rolling)."""
    fx = fy = fw = 0.0
    for i, (rx, ry, rw) in enumerate(resistances):
        if pattern >> i & 1:
            fx -= rx
            fy -= ry
            fw -= rw
        else:
            fx += rx
            fy += ry
            fw += rw
    return fx, fy, fw


def axis_parameters(
    wheels: Sequence[WheelConstants], body: Body, wheel_radius: float
) -> tuple[tuple[int, float, float, float, float], ...] | None:
    """(axis, alpha, beta, gamma, delta) of each chassis axis for ``exact_axis``, or None when
    the chassis does not split into independent axes (unlike motors, coupled J^T J)."""
    first = astuple(wheels[0])[3:]
    if any(astuple(wheel)[3:] != first for wheel in wheels):
        return None
    rows = body.rows
    jtj = [[sum(row[a] * row[b] for row in rows) for b in range(3)] for a in range(3)]
    if any(abs(jtj[a][b]) > 1e-12 for a in range(3) for b in range(3) if a != b):
        return None
    w = wheels[0]
    r = wheel_radius
    mass = (body.mass[0], body.mass[3], body.mass[5])
    axes = (0, 1, 2) if body.holonomic else (0, 2)
    return tuple(
        (
            a,
            w.g * (w.kf + w.kp) / (r * mass[a]),
            w.g * w.ki / (r * mass[a]),
            w.g * (w.kp + w.ke) * jtj[a][a] / (r * r * mass[a]),
            jtj[a][a] / r,
        )
        for a in axes
    )


class ExactSteps:
    """Exact steps of a chassis whose axes split (``axis_parameters``), all wheels rolling; it
    reads the ``motors``' commands and steps their integrators. ``targets`` is ``J^T`` of the
    velocity commands (set with them); ``forget()`` after any other change of state."""

    def __init__(
        self,
        axes: tuple[tuple[int, float, float, float, float], ...],
        wheels: Sequence[WheelConstants],
        body: Body,
        motors: DriveMotors,
        wheel_radius: float,
    ) -> None:
        self.axes = axes
        #: Per axis, the summed integrators' loss per unit of travel, (J^T J)_aa / r: the axis'
        #: ``delta`` (0 for a differential drive's vy).
        deltas = {axis: delta for axis, _, _, _, delta in axes}
        self.deltas = (deltas.get(0, 0.0), deltas.get(1, 0.0), deltas.get(2, 0.0))
        self.body = body
        self.motors = motors
        self.inv_r = 1.0 / wheel_radius
        self.friction = any(wheel.rolling_resistance > 0.0 for wheel in wheels)
        self.holonomic = body.holonomic
        inv_r = self.inv_r
        #: Per wheel (plain tuples: a NamedTuple unpacks through its iterator), its Jacobian row
        #: over the wheel radius (its speed in rad/s is the row times the chassis velocity, the
        #: angle it turns the row times the chassis' travel) and ``1 << i``, its place in a
        #: ``friction_table`` index.
        self.wheels = tuple(
            (w.jx * inv_r, w.jy * inv_r, w.jw * inv_r, 1 << i) for i, w in enumerate(wheels)
        )
        w = wheels[0]
        #: The motor constants, every wheel's: ke (V per rad/s), 1 / R (1 / ohm), kp (V per
        #: rad/s), ki (V per rad) and kf + kp (V per rad/s).
        self.motor = (w.ke, w.inv_res, w.kp, w.ki, w.kf + w.kp)
        self.current_limit = w.current_limit  #: A
        #: The battery's open-circuit voltage (V), its square and four times its resistance.
        v, resistance = motors.open_circuit, motors.resistance
        self._battery = (v, v * v, 4.0 * resistance)
        self._constants(wheels, body)
        self.targets: Vector = (0.0, 0.0, 0.0)
        self._cache: dict[float, tuple[AxisCoefficients, ...]] = {}
        self._h = -1.0  # the last step's length and its coefficients
        self._now: tuple[AxisCoefficients, ...] = ()
        #: The next step's start when the last step was exact, else None (found anew).
        self.next: _ExactStart | None = None

    def _constants(self, wheels: Sequence[WheelConstants], body: Body) -> None:
        """The rolling resistance of each direction pattern (``friction_table``) and the traction
        bound: while every motor current is within ``I`` and the Coriolis accelerations are
        ``(cx, cy)``, no tread force exceeds its traction if
        ``I <= (margin - kx |cx| - ky |cy|) / per_amp`` (``traction_bound``)."""
        diagonal = (body.mass[0], body.mass[3], body.mass[5])
        # Each wheel's rolling resistance as a chassis acceleration (m/s^2, m/s^2, rad/s^2) when
        # it rolls forward.
        resistances = [
            tuple(row[a] * w.rolling_resistance / diagonal[a] for a in range(3))
            for row, w in zip(body.rows, wheels, strict=True)
        ]
        self.resistances = resistances
        self.friction_table = tuple(
            _friction_of(resistances, pattern) for pattern in range(1 << len(wheels))
        )
        # Tread force = tau / r - (I_w / r^2) J_i . a, with |a_axis| at most the motors' share
        # (sum_j |J_j,axis| kt I / (r M_axis)), the friction's and the Coriolis term's.
        inv_r = self.inv_r
        k = body.wheel_inertia * inv_r * inv_r
        rows = body.rows
        columns = [sum(abs(row[axis]) for row in rows) for axis in range(3)]
        spans = [k * max(abs(row[axis]) for row in rows) for axis in range(3)]
        kt = max(w.g / w.inv_res for w in wheels)
        per_amp = kt * inv_r + sum(
            spans[a] * columns[a] * kt * inv_r / diagonal[a] for a in range(3)
        )
        friction = sum(spans[a] * sum(abs(e[a]) for e in resistances) for a in range(3))
        margin = min(w.traction for w in wheels) - friction
        self.traction_bound = (
            margin / per_amp,
            spans[0] * body.mass_body / diagonal[0] / per_amp,
            spans[1] * body.mass_body / diagonal[1] / per_amp,
        )

    def forget(self) -> None:
        """The state changed other than by an exact step: find the next start anew."""
        self.next = None

    def _coefficients(self, h: float) -> tuple[AxisCoefficients, ...]:
        # Keyed by h to the picosecond: clock round-off must not make every loop a new entry.
        key = round(h, 12)
        coefficients = self._cache.get(key)
        if coefficients is None:
            if len(self._cache) > 64:
                self._cache.clear()
            coefficients = tuple(
                axis_coefficients(alpha, beta, gamma, delta, key)
                for _, alpha, beta, gamma, delta in self.axes
            )
            self._cache[key] = coefficients
        return coefficients

    def step(self, h: float, vx: float, vy: float, w: float, high: float) -> ExactEnd | None:
        """One exact step of ``h`` s from the chassis velocity ``(vx, vy, w)`` (m/s, m/s, rad/s)
        at bus voltage ``high`` V, or None (state untouched) when it would leave the common
        case.

        In plain floats, every control loop: the largest current with which no tread force can
        exceed its traction, the Coriolis rotation, then the chassis' motion (each axis' end
        speed and travel, linear in its start speed, the summed integrators, its target and the
        friction; dZ/dt = U - delta v on each axis), whose wheels ``_end`` checks. A step in
        which wheels cross zero is taken again with their friction reversed at the crossing."""
        if h != self._h:
            self._h, self._now = h, self._coefficients(h)
        start = self.next or self._start(vx, vy, w)
        if start is None:
            return None  # a wheel at rest: let the sub-steps decide whether it sticks
        base, kx, ky = self.traction_bound
        cy, cx = w * vy, w * vx  # the Coriolis terms, their sizes without abs() calls
        limit = base - kx * (cy if cy > 0.0 else -cy) - ky * (cx if cx > 0.0 else -cx)
        if limit > self.current_limit:
            limit = self.current_limit
        elif limit < 0.0:
            return None  # the Coriolis terms alone could overdrive a wheel
        if w != 0.0 and self.holonomic:
            body = self.body
            if body.diagonal:  # ``Body.coriolis`` on a diagonal mass matrix, inline
                rate_x, rate_y = body.coriolis_rates
                p = rate_x * h * w
                q = rate_y * h * w
                bx = vx + p * vy
                by = vy - q * vx
                inv_det = 1.0 / (1.0 + p * q)
                vx, vy = (bx + p * by) * inv_det, (by - q * bx) * inv_det
            else:
                vx, vy, w = body.coriolis(h, vx, vy, w)
        zx, zy, zw = start[2]
        fx, fy, fw = self.friction_table[start[1]]
        ux, uy, uw = self.targets
        dx, dy, dw = self.deltas
        coefficients = self._now
        crossed = None  # then the wheels (bits) whose friction reverses within the step
        while True:
            vv, vz, vu, vf, qv, qz, qu, qf = coefficients[0]
            vx1 = vv * vx + vz * zx + vu * ux + vf * fx
            qx = qv * vx + qz * zx + qu * ux + qf * fx
            if self.holonomic:
                vv, vz, vu, vf, qv, qz, qu, qf = coefficients[1]
                vy1 = vv * vy + vz * zy + vu * uy + vf * fy
                qy = qv * vy + qz * zy + qu * uy + qf * fy
            else:
                vy1 = qy = 0.0
            vv, vz, vu, vf, qv, qz, qu, qf = coefficients[-1]
            w1 = vv * w + vz * zw + vu * uw + vf * fw
            qw = qv * w + qz * zw + qu * uw + qf * fw
            integrals = (zx + h * ux - dx * qx, zy + h * uy - dy * qy, zw + h * uw - dw * qw)
            end = self._end(vx1, vy1, w1, qx, qy, qw, integrals, start, limit, crossed, high)
            if end.__class__ is not list:
                return end
            if crossed is not None:
                return None
            # Wheels cross zero within the step: their friction reverses there.
            (fx, fy, fw), crossed = self._reversed(start[0], (fx, fy, fw), end)

    def _reversed(
        self, speeds: list[float], friction: Vector, crossings: list[tuple[int, float]]
    ) -> tuple[Vector, int]:
        """The rolling resistance over a step in which each wheel of ``crossings`` crosses zero
        at its fraction of the step (against its start speed's sign before, reversed after), and
        those wheels' bits."""
        fx, fy, fw = friction
        crossed = 0
        for i, fraction in crossings:
            rx, ry, rw = self.resistances[i]
            change = 2.0 * (1.0 - fraction) * (1.0 if speeds[i] > 0.0 else -1.0)
            fx += change * rx
            fy += change * ry
            fw += change * rw
            crossed |= 1 << i
        return (fx, fy, fw), crossed

    def _start(self, vx: float, vy: float, w: float) -> _ExactStart | None:
        """The start of an exact step at chassis velocity ``(vx, vy, w)``, or None when a wheel
        is at rest (with rolling resistance)."""
        speeds: list[float] = []
        zx = zy = zw = 0.0
        pattern = 0
        for (jx, jy, jw, bit), z, row in zip(
            self.wheels, self.motors.integral, self.body.rows, strict=True
        ):
            speed = jx * vx + jy * vy + jw * w
            if speed > 0.0:
                pattern += bit
            elif self.friction and not speed < 0.0:
                return None
            speeds.append(speed)
            zx += row[0] * z
            zy += row[1] * z
            zw += row[2] * z
        return speeds, pattern, (zx, zy, zw)

    def _end(
        self,
        vx1: float,
        vy1: float,
        w1: float,
        qx: float,
        qy: float,
        qw: float,
        integrals: Vector,
        start: _ExactStart,
        limit: float,
        crossed: int | None,
        high: float,
    ) -> ExactEnd | list[tuple[int, float]] | None:
        """The exact step from ``start`` whose chassis motion is the end velocity ``(vx1, vy1,
        w1)`` and the travel ``(qx, qy, qw)``, with the summed ``integrals`` at its end: the
        motors' integrators stepped, ``next`` set from its end. None when a loop is outside its
        linear range (bus voltage ``high`` V, ``limit`` A >= 0) at the start or the end, or a
        wheel's speed crosses zero other than as ``crossed`` (bit ``i`` for wheel ``i``) says;
        otherwise (``crossed`` None) the wheels whose speed crosses zero, with the fraction of
        the step at which they do. A loop is linear while its voltage is within the bus and the
        voltage across its winding, R times its current, within R times the current limit.

        The end state: integrators, wheel speeds, the wheels rolling forward (bits), those that
        stop exactly or (first pass) cross zero. No start speed is zero: a wheel crosses zero
        where its direction bit flips or its end speed is zero (and then it stops: the sub-steps
        decide whether it sticks). The range checks are two comparisons joined by ``and``, which
        cost less than a chained one or abs(); the loop's zip has one entry per wheel in each
        sequence by construction (no strict=, whose keyword costs every loop); the battery's
        voltage is ``bus_voltage()`` of the loops' set-voltage load alone, inline."""
        h = self._h
        starts, start_pattern, _ = start
        ke, inv_res, kp, ki, kfp = self.motor
        low, high_drop, low_drop = -high, limit / inv_res, -limit / inv_res
        friction_on = self.friction
        ends: list[float] = []
        speeds: list[float] = []
        power = 0.0  # sum of volts times winding voltage (V^2)
        pattern = flagged = 0
        motors = self.motors
        for (jx, jy, jw, bit), target, z, speed in zip(  # noqa: B905
            self.wheels, motors.command, motors.integral, starts
        ):
            feedforward = kfp * target
            volts = feedforward - kp * speed + ki * z
            drop = volts - ke * speed
            if not (low <= volts and volts <= high and low_drop <= drop and drop <= high_drop):
                return None  # outside the linear range at the start
            end_speed = jx * vx1 + jy * vy1 + jw * w1
            z += h * target - (jx * qx + jy * qy + jw * qw)
            volts = feedforward - kp * end_speed + ki * z
            drop = volts - ke * end_speed
            if not (low <= volts and volts <= high and low_drop <= drop and drop <= high_drop):
                if crossed is None and friction_on and end_speed * speed <= 0.0:
                    flagged += bit  # it crosses zero: the first pass only finds which do
                    continue
                return None
            power += volts * drop
            ends.append(z)
            speeds.append(end_speed)
            if end_speed > 0.0:
                pattern += bit
            elif not end_speed < 0.0:
                flagged += bit
        if friction_on:
            if (start_pattern ^ pattern) | flagged != (crossed or 0):
                return None if crossed is not None else self._crossings(starts, vx1, vy1, w1)
            self.next = None if flagged else (speeds, pattern, integrals)
        else:
            self.next = (speeds, pattern, integrals)
        motors.integral[:] = ends
        if motors.resistance:
            open_circuit, square, four_r = self._battery
            disc = square - four_r * (power * inv_res)
            high = (open_circuit + sqrt(disc)) / 2.0 if disc > 0.0 else open_circuit / 2.0
        return vx1, vy1, w1, qx, qy, qw, high, speeds

    def _crossings(self, starts: list[float], vx: float, vy: float, w: float) -> list:
        """The wheels whose speed goes from ``starts`` (rad/s) through zero to the end speed at
        the chassis velocity ``(vx, vy, w)``, each with the (linearly interpolated) fraction of
        the step at which it does."""
        found = []
        for i, ((jx, jy, jw, _), s0) in enumerate(zip(self.wheels, starts, strict=True)):
            s = jx * vx + jy * vy + jw * w
            if s * s0 <= 0.0:
                found.append((i, s0 / (s0 - s)))
        return found
