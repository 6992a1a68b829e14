"""The drive motors and the battery: each motor's torque over a sub-step as a line in its wheel's
speed, from its regime, and the bus voltage the motors draw the battery down to.

A power command applies ``duty * bus_voltage``; a velocity command goes through the controller's
PI + feedforward loop (``VelocityGains``), clamped to the bus, with anti-windup. The winding
current is ``(V - ke w) / R``, current-limited, and the torque ``kt`` times it. At zero power the
windings are shorted (``BRAKE``: back-EMF braking) or left open (``FLOAT``: no torque). The
battery has an internal resistance: ``bus_voltage = V_oc - R_b I`` with ``I`` the current the
motor drivers draw (``sum V_i I_i / bus_voltage``), so stalled motors pull it down.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from robotlib.hardware.devices import ControlMode
from sim.plants.physics.parameters import WheelConstants
from sim.plants.plant import WheelCommand

#: A motor's regime over a sub-step: the linear velocity loop (at a set voltage), a set duty of the
#: bus voltage (power commands, a saturated loop; zero duty shorts the windings), the current
#: limit, or open windings (zero power with ``FLOAT``).
LOOP, DUTY, LIMIT, OPEN = "loop", "duty", "limit", "open"
_VELOCITY = ControlMode.VELOCITY


def bus_voltage(
    open_circuit: float,
    resistance: float,
    power: float,
    conductance: float = 0.0,
    back_emf: float = 0.0,
) -> float:
    """Bus voltage (V) of a battery of ``open_circuit`` V and internal ``resistance`` ohm whose
    load draws ``power / V + conductance * V - back_emf`` A at bus voltage ``V``: motors held at a
    set voltage draw a set ``power`` (W); motors at a set duty ``d`` draw ``d (d V - ke w) / R``,
    summed as ``conductance = sum d^2 / R`` (S) and ``back_emf = sum d ke w / R`` (A). The larger
    root of ``(1 + R G) V^2 - (V_oc + R H) V + R P = 0``; past the battery's maximum power it
    stays at the voltage of that maximum."""
    a = 1.0 + resistance * conductance
    b = open_circuit + resistance * back_emf
    disc = b * b - 4.0 * a * resistance * power
    return (b + math.sqrt(disc)) / (2.0 * a) if disc > 0.0 else b / (2.0 * a)


class DriveMotors:
    """The drive wheels' motors, their velocity loops and the battery they share.

    Per motor (lists, wheel order): ``velocity_mode``, ``command`` (rad/s or duty; a new list
    at each ``apply``), ``coast``
    (open windings), the loop's ``integral`` (rad), and over a sub-step its ``regime`` and
    ``level`` (its voltage at a set voltage, its duty at a set duty) and its torque line
    ``a - c * speed`` (N m, N m s; ``a``, ``c``).
    """

    def __init__(
        self, wheels: Sequence[WheelConstants], open_circuit: float, resistance: float
    ) -> None:
        self.wheels = tuple(wheels)
        self.open_circuit = open_circuit
        self.resistance = resistance
        n = len(self.wheels)
        self.velocity_mode = [False] * n
        self.command = [0.0] * n
        self.coast = [False] * n
        self.integral = [0.0] * n
        self.demand = [0.0] * n
        self.regime = [OPEN] * n
        self.level = [0.0] * n
        self.a = [0.0] * n
        self.c = [0.0] * n
        self._all_velocity = False  # whether the last commands were all velocity commands
        #: Each wheel's Jacobian row (plain tuples, unpacked in the loops).
        self.rows = tuple((wheel.jx, wheel.jy, wheel.jw) for wheel in self.wheels)

    def apply(self, commands: Sequence[WheelCommand]) -> tuple[float, float, float] | None:
        """Take ``commands`` (one per motor) from now. When every one is a velocity command, their
        sum through the Jacobian, ``J^T command`` (what the exact steps drive each chassis axis
        with); else None. A motor leaving its velocity loop clears its integrator."""
        # One loop, the fields by index: a NamedTuple unpacks through its iterator, dearer.
        values = []
        ux = uy = uw = 0.0
        # one command per wheel by construction: no strict=, whose keyword costs every loop
        for command, (jx, jy, jw) in zip(commands, self.rows):  # noqa: B905
            if command[0] is not _VELOCITY:
                return self._apply_mixed(commands)
            value = command[1]
            values.append(value)
            ux += jx * value
            uy += jy * value
            uw += jw * value
        self.command = values
        if not self._all_velocity:
            self._all_velocity = True
            self.velocity_mode[:] = [True] * len(values)
            self.coast[:] = [False] * len(values)
        return ux, uy, uw

    def _apply_mixed(self, commands: Sequence[WheelCommand]) -> None:
        """``apply`` when a command is not a velocity command."""
        self.command = [value for _, value, _ in commands]
        self._all_velocity = False
        velocity_mode, coasting, integral = self.velocity_mode, self.coast, self.integral
        for i, (mode, value, coast) in enumerate(commands):
            if mode is _VELOCITY:
                velocity_mode[i] = True
                coasting[i] = False
            else:
                velocity_mode[i] = False
                integral[i] = 0.0
                coasting[i] = coast and value == 0.0

    def reset(self) -> None:
        """Clear the loops' integrators."""
        self.integral[:] = [0.0] * len(self.wheels)

    def torque_lines(self, h: float, speeds: Sequence[float], vb: float) -> float:
        """Each motor's torque over a sub-step of ``h`` s as the line ``a - c * speed`` of its
        wheel's end speed, from its regime at the wheel ``speeds`` (rad/s) of the start; its
        loop integrator; and the bus voltage (V, from ``vb`` V) the motors draw it down to."""
        for i, wheel in enumerate(self.wheels):
            if self.velocity_mode[i]:
                target = self.command[i]
                self.demand[i] = (
                    wheel.kf * target
                    + wheel.kp * (target - speeds[i])
                    + wheel.ki * self.integral[i]
                )
        loads = self._loads(vb, speeds)
        if self.resistance:
            # The regimes at the bus voltage they draw: judged at the last one, then again at the
            # new one until they agree (a loop at the battery's limit must not flip each step).
            for _ in range(4):
                old, vb = vb, bus_voltage(self.open_circuit, self.resistance, *loads)
                if not self._regime_may_change(old, vb):
                    break
                regimes = list(self.regime)
                loads = self._loads(vb, speeds)
                if regimes == self.regime:
                    break
        for i, wheel in enumerate(self.wheels):
            regime, level, speed = self.regime[i], self.level[i], speeds[i]
            if self.velocity_mode[i]:
                error = self.command[i] - speed
                if regime is LOOP or (error > 0.0) != (level > 0.0):
                    self.integral[i] += h * error  # anti-windup: saturated, only back out
            if regime is LOOP:
                a, c = wheel.g * (level + wheel.kp * speed), wheel.c_loop
            elif regime is DUTY:
                a, c = wheel.g * level * vb, wheel.c_open
            elif regime is LIMIT:
                a, c = math.copysign(wheel.torque_limit, level - wheel.ke * speed), 0.0
            else:
                a = c = 0.0
            self.a[i], self.c[i] = a, c
        return vb

    def _loads(self, vb: float, speeds: Sequence[float]) -> tuple[float, float, float]:
        """Each motor's regime (``regime``) and level (``level``) at bus voltage ``vb`` and wheel
        ``speeds``; and the battery load they make, as ``bus_voltage``'s (power, conductance,
        back_emf)."""
        power = conductance = back_emf = 0.0
        for i, wheel in enumerate(self.wheels):
            speed = speeds[i]
            if self.coast[i]:
                self.regime[i], self.level[i] = OPEN, 0.0
                continue
            if self.velocity_mode[i]:
                volts = self.demand[i]
                regime, level = LOOP, volts
                if not -vb <= volts <= vb:
                    regime, level = DUTY, (1.0 if volts > 0.0 else -1.0)
                    volts = level * vb
            else:
                regime, level = DUTY, self.command[i]
                volts = level * vb
            current = (volts - wheel.ke * speed) * wheel.inv_res
            if not -wheel.current_limit <= current <= wheel.current_limit:
                # The driver lowers the voltage to hold the current at its limit.
                current = math.copysign(wheel.current_limit, current)
                regime, level = LIMIT, wheel.ke * speed + current / wheel.inv_res
            self.regime[i], self.level[i] = regime, level
            if regime is DUTY:
                conductance += level * level * wheel.inv_res
                back_emf += level * wheel.ke * speed * wheel.inv_res
            else:
                power += level * current
        return power, conductance, back_emf

    def _regime_may_change(self, old: float, new: float) -> bool:
        """Whether a bus voltage of ``new`` rather than ``old`` V could move a motor to another
        regime: a velocity loop's demand between the two, or a motor at a set duty or the
        current limit (whose current depends on it)."""
        low, high = (old, new) if old < new else (new, old)
        for i, regime in enumerate(self.regime):
            if regime is DUTY and self.command[i] or regime is LIMIT:
                return True
            if regime is LOOP and low <= abs(self.demand[i]) <= high:
                return True
        return False
