"""Immutable 2-D geometry values in the project frame.

The frame (WPILib / ROS REP-103): +x forward, +y left, angles counter-clockwise positive and
wrapped to (-pi, pi]. Lengths in metres, angles in radians.

``Pose2d.exp`` and ``Pose2d.log`` are the exact SE(2) exponential and logarithm, with series
expansions near zero rotation so that straight-line motion is exact rather than 0/0.
"""

from __future__ import annotations

import math
import types
from collections.abc import Iterator
from typing import Self

from robotlib.errors import InputError
from robotlib.validation import warn_if_degrees

_TWO_PI = 2.0 * math.pi
_PI = math.pi
_sin, _cos, _atan2 = math.sin, math.cos, math.atan2
_SERIES_THRESHOLD = 1e-4
DEFAULT_TOLERANCE = 1e-9


def wrap_angle(radians: float) -> float:
    """Wrap an angle to (-pi, pi]; NaN, infinity or a non-number raises ``InputError``."""
    try:
        wrapped = math.remainder(radians, _TWO_PI)
    except (TypeError, ValueError, OverflowError):
        wrapped = math.nan
    if wrapped != wrapped:  # NaN: not a number, or infinite
        raise InputError(f"wrap_angle: radians must be a finite number, got {radians!r}")
    return math.pi if wrapped <= -math.pi else wrapped


def _finite(kind: str, name: str, value: float) -> float:
    """``value`` as a float; a NaN, infinite or non-number value raises ``InputError``."""
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):
        number = math.nan
    if not math.isfinite(number) or isinstance(value, bool | str):
        raise InputError(f"{kind}: {name} must be a finite number, got {value!r}")
    return number


def _factor(kind: str, value: object) -> float:
    """A multiplier: a finite real number, else ``InputError`` naming ``kind``."""
    if type(value) is float and value - value == 0.0:
        return value
    return _finite(kind, "the factor", value)


def _divisor(kind: str, value: object) -> float:
    """A divisor: a finite real number other than 0, else ``InputError`` naming ``kind``."""
    value = _finite(kind, "the divisor", value)
    if value == 0.0:
        raise InputError(f"{kind}: division by zero")
    return value


def _cos_sin(kind: str, heading: float | Rotation2d) -> tuple[float, float]:
    """The cosine and sine of ``heading`` (rad or a ``Rotation2d``), checked."""
    if isinstance(heading, Rotation2d):
        return heading.cos, heading.sin
    heading = _finite(kind, "robot_heading", heading)
    return math.cos(heading), math.sin(heading)


def _expect(kind: str, value: object, expected: type | types.UnionType) -> None:
    if not isinstance(value, expected):
        kinds = getattr(expected, "__args__", (expected,))
        wanted = " or ".join(k.__name__ for k in kinds)
        raise InputError(f"{kind}: expected a {wanted}, got {value!r}")


def _log_coefficients(dtheta: float) -> tuple[float, float]:
    """``(a, dtheta / 2)`` with ``a = (dtheta / 2) * cot(dtheta / 2)``: the SE(2) log's inverse
    V matrix is ``[[a, half], [-half, a]]``. Written with half-angle sine and cosine, so it does
    not lose precision to ``1 - cos(dtheta)`` cancelling just above the series threshold."""
    half = dtheta / 2.0
    if abs(dtheta) < _SERIES_THRESHOLD:
        theta_sq = dtheta * dtheta
        return 1.0 - theta_sq / 12.0 - theta_sq * theta_sq / 720.0, half
    return half * math.cos(half) / math.sin(half), half


class Rotation2d:
    """An angle in radians, wrapped to (-pi, pi], with its cosine and sine kept alongside."""

    __slots__ = ("_radians", "_cos", "_sin")

    def __init__(self, radians: float = 0.0) -> None:
        radians = _finite("Rotation2d", "radians", radians)
        self._radians = wrap_angle(radians)
        self._cos = math.cos(self._radians)
        self._sin = math.sin(self._radians)

    @classmethod
    def from_degrees(cls, degrees: float) -> Rotation2d:
        return cls(math.radians(_finite("Rotation2d.from_degrees", "degrees", degrees)))

    @classmethod
    def from_vector(cls, x: float, y: float) -> Rotation2d:
        """The direction of the vector (x, y); the zero vector gives angle 0."""
        x, y = _finite("Rotation2d.from_vector", "x", x), _finite("Rotation2d.from_vector", "y", y)
        norm = math.hypot(x, y)
        if norm < 1e-12:
            return cls(0.0)
        return cls._from_parts(math.atan2(y, x), x / norm, y / norm)

    @classmethod
    def _from_parts(cls, radians: float, cos: float, sin: float) -> Rotation2d:
        rotation = cls.__new__(cls)
        rotation._radians = math.pi if radians <= -math.pi else radians
        rotation._cos = cos
        rotation._sin = sin
        return rotation

    @property
    def radians(self) -> float:
        return self._radians

    @property
    def degrees(self) -> float:
        return math.degrees(self._radians)

    @property
    def cos(self) -> float:
        return self._cos

    @property
    def sin(self) -> float:
        return self._sin

    @property
    def tan(self) -> float:
        return self._sin / self._cos

    def rotate_by(self, other: Rotation2d) -> Rotation2d:
        """This angle plus ``other``, composed through cos/sin (no drift from repeated wraps)."""
        _expect("Rotation2d.rotate_by", other, Rotation2d)
        cos = self._cos * other._cos - self._sin * other._sin
        sin = self._cos * other._sin + self._sin * other._cos
        return Rotation2d._from_parts(math.atan2(sin, cos), cos, sin)

    def __add__(self, other: Rotation2d) -> Rotation2d:
        return self.rotate_by(other)

    def __sub__(self, other: Rotation2d) -> Rotation2d:
        return self.rotate_by(-other)

    def __neg__(self) -> Rotation2d:
        return Rotation2d._from_parts(-self._radians, self._cos, -self._sin)

    def __mul__(self, scalar: float) -> Rotation2d:
        return Rotation2d(self._radians * _factor("Rotation2d * x", scalar))

    def is_close(self, other: Rotation2d, tolerance: float = DEFAULT_TOLERANCE) -> bool:
        """True when the two angles differ by at most ``tolerance`` radians (across the wrap)."""
        return abs(wrap_angle(self._radians - other._radians)) <= tolerance

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Rotation2d):
            return NotImplemented
        return self._radians == other._radians

    def __hash__(self) -> int:
        return hash(self._radians)

    def __repr__(self) -> str:
        return f"Rotation2d({self._radians!r})"


class Translation2d:
    """A vector (x, y) in metres; a point on the field or an offset in some frame."""

    __slots__ = ("_x", "_y")

    def __init__(self, x: float = 0.0, y: float = 0.0) -> None:
        self._x = _finite("Translation2d", "x", x)
        self._y = _finite("Translation2d", "y", y)

    @classmethod
    def from_polar(cls, distance: float, angle: Rotation2d) -> Translation2d:
        distance = _finite("Translation2d.from_polar", "distance", distance)
        _expect("Translation2d.from_polar", angle, Rotation2d)
        return cls(distance * angle.cos, distance * angle.sin)

    @property
    def x(self) -> float:
        return self._x

    @property
    def y(self) -> float:
        return self._y

    def norm(self) -> float:
        """Length of the vector (m)."""
        return math.hypot(self._x, self._y)

    def angle(self) -> Rotation2d:
        """Direction of the vector."""
        return Rotation2d.from_vector(self._x, self._y)

    def distance(self, other: Translation2d) -> float:
        """Euclidean distance to ``other`` (m)."""
        return math.hypot(self._x - other._x, self._y - other._y)

    def rotate_by(self, rotation: Rotation2d) -> Translation2d:
        """This vector rotated counter-clockwise by ``rotation``."""
        _expect("Translation2d.rotate_by", rotation, Rotation2d)
        c, s = rotation.cos, rotation.sin
        x, y = self._x, self._y
        return _result("Translation2d.rotate_by", x * c - y * s, x * s + y * c)

    def dot(self, other: Translation2d) -> float:
        return self._x * other._x + self._y * other._y

    def cross(self, other: Translation2d) -> float:
        """The z component of the 3-D cross product (positive when ``other`` is to the left)."""
        return self._x * other._y - self._y * other._x

    def interpolate(self, other: Translation2d, fraction: float) -> Translation2d:
        """The point ``fraction`` of the way from this point to ``other``."""
        _expect("Translation2d.interpolate", other, Translation2d)
        fraction = _factor("Translation2d.interpolate", fraction)
        return Translation2d(
            self._x + (other._x - self._x) * fraction, self._y + (other._y - self._y) * fraction
        )

    def __add__(self, other: Translation2d) -> Translation2d:
        return _result("Translation2d + Translation2d", self._x + other._x, self._y + other._y)

    def __sub__(self, other: Translation2d) -> Translation2d:
        return _result("Translation2d - Translation2d", self._x - other._x, self._y - other._y)

    def __neg__(self) -> Translation2d:
        return _translation(-self._x, -self._y)

    def __mul__(self, scalar: float) -> Translation2d:
        scalar = _factor("Translation2d * x", scalar)
        return Translation2d(self._x * scalar, self._y * scalar)

    __rmul__ = __mul__

    def __truediv__(self, scalar: float) -> Translation2d:
        scalar = _divisor("Translation2d / x", scalar)
        return Translation2d(self._x / scalar, self._y / scalar)

    def __iter__(self) -> Iterator[float]:
        yield self._x
        yield self._y

    def is_close(self, other: Translation2d, tolerance: float = DEFAULT_TOLERANCE) -> bool:
        """True when the two points are within ``tolerance`` metres of each other."""
        return self.distance(other) <= tolerance

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Translation2d):
            return NotImplemented
        return self._x == other._x and self._y == other._y

    def __hash__(self) -> int:
        return hash((self._x, self._y))

    def __repr__(self) -> str:
        return f"Translation2d(x={self._x!r}, y={self._y!r})"


#: An object of a class without running its ``__init__`` (hot paths fill in its fields).
_new = object.__new__


def _translation(x: float, y: float) -> Translation2d:
    """A ``Translation2d`` from components already known to be finite floats (hot paths)."""
    translation = object.__new__(Translation2d)
    translation._x = x
    translation._y = y
    return translation


def _result(kind: str, x: float, y: float) -> Translation2d:
    """A ``Translation2d`` from the floats an operation computed from finite operands, which may
    have overflowed to infinity (or inf - inf = NaN): ``InputError`` naming ``kind`` then."""
    if (x - x) + (y - y) == 0.0:  # NaN unless both are finite: one cheap test on the hot path
        return _translation(x, y)
    raise InputError(
        f"{kind}: the result is out of range (x={x!r}, y={y!r}); an operand is too large"
    )


class _Triple:
    """What the three-component values share: finite float components, immutability, value
    equality with their own type only, arithmetic component by component."""

    __slots__ = ()
    _names: tuple[str, str, str]

    def _values(self) -> tuple[float, float, float]:
        raise NotImplementedError

    def __iter__(self) -> Iterator[float]:
        return iter(self._values())

    def __add__(self, other: object) -> Self:
        if type(other) is not type(self):
            return NotImplemented
        a, b, c = self._values()
        x, y, z = other._values()
        return type(self)(a + x, b + y, c + z)

    def __sub__(self, other: object) -> Self:
        if type(other) is not type(self):
            return NotImplemented
        a, b, c = self._values()
        x, y, z = other._values()
        return type(self)(a - x, b - y, c - z)

    def __mul__(self, scalar: float) -> Self:
        scalar = _factor(f"{type(self).__name__} * x", scalar)
        a, b, c = self._values()
        return type(self)(a * scalar, b * scalar, c * scalar)

    __rmul__ = __mul__

    def __truediv__(self, scalar: float) -> Self:
        scalar = _divisor(f"{type(self).__name__} / x", scalar)
        a, b, c = self._values()
        return type(self)(a / scalar, b / scalar, c / scalar)

    def __neg__(self) -> Self:
        a, b, c = self._values()
        return type(self)(-a, -b, -c)

    def is_close(self, other: Self, tolerance: float = DEFAULT_TOLERANCE) -> bool:
        """True when every component differs by at most ``tolerance``."""
        return all(abs(p - q) <= tolerance for p, q in zip(self, other, strict=True))

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self._values() == other._values()

    def __hash__(self) -> int:
        return hash((type(self).__name__, *self._values()))

    def __repr__(self) -> str:
        parts = ", ".join(f"{n}={v!r}" for n, v in zip(self._names, self._values(), strict=True))
        return f"{type(self).__name__}({parts})"


def _finite_triple(
    kind: str, names: tuple[str, str, str], a: float, b: float, c: float
) -> tuple[float, float, float]:
    """The three components as floats; a NaN, infinite or non-number one raises ``InputError``
    naming it."""
    isfinite = math.isfinite
    try:
        a, b, c = float(a), float(b), float(c)
        if isfinite(a) and isfinite(b) and isfinite(c):
            return a, b, c
    except (TypeError, ValueError, OverflowError):
        pass
    for name, value in zip(names, (a, b, c), strict=True):
        if not isinstance(value, int | float):
            raise InputError(f"{kind}: {name} must be a finite number, got {value!r}")
        _finite(kind, name, value)
    raise AssertionError("unreachable")


class Twist2d(_Triple):
    """A constant-velocity motion over one step, in the frame of the pose it starts from.

    ``dx`` forward (m), ``dy`` left (m), ``dtheta`` counter-clockwise (rad); not wrapped.
    """

    __slots__ = ("_dx", "_dy", "_dtheta")
    _names = ("dx", "dy", "dtheta")

    def __init__(self, dx: float = 0.0, dy: float = 0.0, dtheta: float = 0.0) -> None:
        self._dx, self._dy, self._dtheta = _finite_triple("Twist2d", self._names, dx, dy, dtheta)

    @property
    def dx(self) -> float:
        return self._dx

    @property
    def dy(self) -> float:
        return self._dy

    @property
    def dtheta(self) -> float:
        return self._dtheta

    def _values(self) -> tuple[float, float, float]:
        return self._dx, self._dy, self._dtheta

    def __iter__(self) -> Iterator[float]:
        return iter((self._dx, self._dy, self._dtheta))


class _RigidBody:
    """What ``Pose2d`` and ``Transform2d`` share: a translation and a rotation, immutable,
    compared by value with their own type only."""

    __slots__ = ("_translation", "_rotation")

    @classmethod
    def from_parts(cls, translation: Translation2d, rotation: Rotation2d) -> Self:
        value = cls.__new__(cls)
        value._translation = translation
        value._rotation = rotation
        return value

    @property
    def translation(self) -> Translation2d:
        return self._translation

    @property
    def rotation(self) -> Rotation2d:
        return self._rotation

    @property
    def x(self) -> float:
        return self._translation._x

    @property
    def y(self) -> float:
        return self._translation._y

    def is_close(
        self,
        other: Self,
        tolerance: float = DEFAULT_TOLERANCE,
        angle_tolerance: float | None = None,
    ) -> bool:
        """True when translations agree within ``tolerance`` m and rotations within
        ``angle_tolerance`` rad (which defaults to ``tolerance``)."""
        return self._translation.is_close(
            other._translation, tolerance
        ) and self._rotation.is_close(
            other._rotation, tolerance if angle_tolerance is None else angle_tolerance
        )

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self._translation == other._translation and self._rotation == other._rotation  # type: ignore[attr-defined]  # same type as self: checked above

    def __hash__(self) -> int:
        return hash((type(self).__name__, self._translation, self._rotation))


def _moved(kind: str, frame: _RigidBody, offset: Translation2d) -> Translation2d:
    """``frame``'s translation plus ``offset`` rotated by ``frame``'s rotation, checked."""
    origin, rotation = frame._translation, frame._rotation
    c, s = rotation._cos, rotation._sin
    dx, dy = offset._x, offset._y
    return _result(kind, origin._x + (dx * c - dy * s), origin._y + (dx * s + dy * c))


class Transform2d(_RigidBody):
    """A rigid motion: a translation (in the starting frame) followed by a rotation."""

    __slots__ = ()

    def __init__(self, x: float = 0.0, y: float = 0.0, rotation: float | Rotation2d = 0.0) -> None:
        self._translation = Translation2d(x, y)
        self._rotation = rotation if isinstance(rotation, Rotation2d) else Rotation2d(rotation)

    @classmethod
    def between(cls, initial: Pose2d, final: Pose2d) -> Transform2d:
        """The transform that takes ``initial`` to ``final`` (so ``initial + t == final``)."""
        relative = final.relative_to(initial)
        return cls.from_parts(relative.translation, relative.rotation)

    def inverse(self) -> Transform2d:
        """The transform that undoes this one."""
        inverse_rotation = -self._rotation
        return Transform2d.from_parts(
            (-self._translation).rotate_by(inverse_rotation), inverse_rotation
        )

    def __add__(self, other: Transform2d) -> Transform2d:
        """This transform followed by ``other`` (expressed in the frame this one ends in)."""
        return Transform2d.from_parts(
            _moved("Transform2d + Transform2d", self, other._translation),
            self._rotation.rotate_by(other._rotation),
        )

    def __mul__(self, scalar: float) -> Transform2d:
        scalar = _factor("Transform2d * x", scalar)
        return Transform2d.from_parts(self._translation * scalar, self._rotation * scalar)

    def __repr__(self) -> str:
        return (
            f"Transform2d(x={self._translation.x!r}, y={self._translation.y!r}, "
            f"rotation={self._rotation.radians!r})"
        )


class Pose2d(_RigidBody):
    """A position (m) and heading (rad, CCW from +x) on the field, or in some other frame."""

    __slots__ = ()

    def __init__(self, x: float = 0.0, y: float = 0.0, heading: float | Rotation2d = 0.0) -> None:
        self._translation = _translation(_finite("Pose2d", "x", x), _finite("Pose2d", "y", y))
        if not isinstance(heading, Rotation2d):
            heading = _finite("Pose2d", "heading", heading)
            if not -math.tau <= heading <= math.tau:
                warn_if_degrees("Pose2d heading", heading, direct=True)
            heading = Rotation2d(heading)
        self._rotation = heading

    @property
    def heading(self) -> float:
        """Heading in radians, (-pi, pi]."""
        return self._rotation._radians

    def _components(self) -> tuple[float, float, float]:
        """``(x, y, heading)`` in one call, for robotlib's own loop (a log row's pose), where
        three property reads cost three calls."""
        translation = self._translation
        return translation._x, translation._y, self._rotation._radians

    def transform_by(self, transform: Transform2d | Pose2d) -> Pose2d:
        """Apply ``transform``, expressed in this pose's own frame.

        A ``Pose2d`` is accepted as the transform from the origin to it, so that
        ``b.transform_by(a.relative_to(b)) == a``.
        """
        _expect("Pose2d.transform_by", transform, Transform2d | Pose2d)
        return Pose2d.from_parts(
            _moved("Pose2d.transform_by", self, transform.translation),
            self._rotation.rotate_by(transform.rotation),
        )

    def __add__(self, transform: Transform2d) -> Pose2d:
        return self.transform_by(transform)

    def __sub__(self, other: Pose2d) -> Transform2d:
        """The transform that takes ``other`` to this pose."""
        return Transform2d.between(other, self)

    def relative_to(self, other: Pose2d) -> Pose2d:
        """This pose expressed in the frame of ``other``."""
        inverse = -other._rotation
        here, there = self._translation, other._translation
        x, y = here._x - there._x, here._y - there._y
        c, s = inverse._cos, inverse._sin
        return Pose2d.from_parts(
            _result("Pose2d.relative_to", x * c - y * s, x * s + y * c),
            self._rotation.rotate_by(inverse),
        )

    def exp(self, twist: Twist2d) -> Pose2d:
        """The pose reached by moving along ``twist`` (in this pose's frame) at constant speed."""
        _expect("Pose2d.exp", twist, Twist2d)
        moving = _MovingPose(self)
        moving.move(twist._dx, twist._dy, twist._dtheta)  # finite: Twist2d checks
        return moving.pose()

    def log(self, end: Pose2d) -> Twist2d:
        """The twist that ``exp`` turns into ``end``; its ``dtheta`` lies in (-pi, pi]."""
        relative = end.relative_to(self)
        dtheta = relative.heading
        a, half = _log_coefficients(dtheta)
        x, y = relative.x, relative.y
        return Twist2d(a * x + half * y, -half * x + a * y, dtheta)

    def __repr__(self) -> str:
        return f"Pose2d(x={self.x!r}, y={self.y!r}, heading={self.heading!r})"


class _MovingPose:
    """A pose kept as plain floats and moved along twists in place, for robotlib's odometry: it
    moves its pose every loop, and a ``Pose2d`` a loop costs three objects (the pose, its
    ``Translation2d`` and ``Rotation2d``) that the loop itself never reads. ``pose()`` builds the
    ``Pose2d`` when one is asked for, once per move.

    ``x``, ``y`` (m), ``heading`` (rad, (-pi, pi]) and its ``cos`` and ``sin`` are the pose's, as
    its ``Translation2d`` and ``Rotation2d`` hold them; treat them as read-only.
    """

    __slots__ = ("x", "y", "heading", "cos", "sin", "_pose")

    def __init__(self, pose: Pose2d) -> None:
        self.set(pose)

    def set(self, pose: Pose2d) -> None:
        """Stand at ``pose`` (which ``pose()`` then returns as it is)."""
        translation, rotation = pose._translation, pose._rotation
        self.x, self.y = translation._x, translation._y
        self.heading, self.cos, self.sin = rotation._radians, rotation._cos, rotation._sin
        self._pose: Pose2d | None = pose

    def pose(self) -> Pose2d:
        """The pose as a ``Pose2d`` (the same object until the next move)."""
        pose = self._pose
        if pose is None:
            # built in place, as Translation2d, Rotation2d._from_parts and from_parts would
            translation = _new(Translation2d)
            translation._x, translation._y = self.x, self.y
            rotation = _new(Rotation2d)
            rotation._radians, rotation._cos, rotation._sin = self.heading, self.cos, self.sin
            pose = self._pose = _new(Pose2d)
            pose._translation, pose._rotation = translation, rotation
        return pose

    def move(self, dx: float, dy: float, dtheta: float) -> None:
        """Move along the twist ``(dx, dy, dtheta)`` (m, m, rad, in the pose's own frame) at
        constant speed: the exact SE(2) exponential, with series expansions near zero rotation.
        Anything but finite floats (NaN, inf, a numpy scalar) goes through ``Twist2d``, which
        converts it or raises its ``InputError``; a result beyond a float raises ``InputError``
        and leaves the pose where it was."""
        # 0.0 when all three are finite and one is a float (x - x is NaN for NaN and inf)
        zero = (dx - dx) + (dy - dy) + (dtheta - dtheta)
        if type(zero) is not float or zero != 0.0:
            dx, dy, dtheta = Twist2d(dx, dy, dtheta)
        sin_theta = _sin(dtheta)
        cos_theta = _cos(dtheta)
        # x * 0.5 is x / 2.0 exactly, and cheaper
        if -_SERIES_THRESHOLD < dtheta < _SERIES_THRESHOLD:
            theta_sq = dtheta * dtheta
            s = 1.0 - theta_sq / 6.0 + theta_sq * theta_sq / 120.0
            c = dtheta * 0.5 - dtheta * theta_sq / 24.0
        else:
            s = sin_theta / dtheta
            # (1 - cos) / theta, in the half-angle form that does not cancel for small theta
            sin_half = _sin(dtheta * 0.5)
            c = 2.0 * sin_half * sin_half / dtheta
        lx, ly = dx * s - dy * c, dx * c + dy * s
        c0, s0 = self.cos, self.sin
        cos = c0 * cos_theta - s0 * sin_theta
        sin = c0 * sin_theta + s0 * cos_theta
        x, y = self.x + lx * c0 - ly * s0, self.y + lx * s0 + ly * c0
        if (x - x) + (y - y) != 0.0:  # NaN unless both are finite
            _result("Pose2d.exp", x, y)  # raises its InputError
        radians = _atan2(sin, cos)
        self.x, self.y = x, y
        self.heading = _PI if radians <= -_PI else radians
        self.cos, self.sin = cos, sin
        self._pose = None


class ChassisSpeeds(_Triple):
    """Velocity of the robot in its own frame: ``vx`` forward and ``vy`` left (m/s), ``omega``
    counter-clockwise (rad/s)."""

    __slots__ = ("_vx", "_vy", "_omega")
    _names = ("vx", "vy", "omega")

    def __init__(self, vx: float = 0.0, vy: float = 0.0, omega: float = 0.0) -> None:
        # three finite floats (a drive's every loop) are taken as they are, without a call;
        # x - x is 0.0 for a finite float, NaN for NaN and inf
        if (
            type(vx) is float
            and type(vy) is float
            and type(omega) is float
            and (vx - vx) + (vy - vy) + (omega - omega) == 0.0
        ):
            self._vx, self._vy, self._omega = vx, vy, omega
            return
        self._vx, self._vy, self._omega = _finite_triple(
            "ChassisSpeeds", self._names, vx, vy, omega
        )

    @property
    def vx(self) -> float:
        return self._vx

    @property
    def vy(self) -> float:
        return self._vy

    @property
    def omega(self) -> float:
        return self._omega

    def _values(self) -> tuple[float, float, float]:
        return self._vx, self._vy, self._omega

    def __iter__(self) -> Iterator[float]:
        return iter((self._vx, self._vy, self._omega))

    @classmethod
    def from_field_relative(
        cls, vx: float, vy: float, omega: float, robot_heading: float | Rotation2d
    ) -> ChassisSpeeds:
        """Robot-frame speeds from field-frame ``vx``, ``vy`` and the robot's field heading (rad
        or a ``Rotation2d``); a NaN, infinite or non-number value raises ``InputError``."""
        c, s = _cos_sin("ChassisSpeeds.from_field_relative", robot_heading)
        vx, vy, omega = _finite_triple("ChassisSpeeds", cls._names, vx, vy, omega)
        return cls(vx * c + vy * s, -vx * s + vy * c, omega)

    def to_field_relative(self, robot_heading: float | Rotation2d) -> ChassisSpeeds:
        """These robot-frame speeds expressed in the field frame; ``robot_heading`` as for
        ``from_field_relative``."""
        c, s = _cos_sin("ChassisSpeeds.to_field_relative", robot_heading)
        return ChassisSpeeds(self.vx * c - self.vy * s, self.vx * s + self.vy * c, self.omega)

    def discretize(self, dt: float) -> ChassisSpeeds:
        """Speeds that, held for ``dt`` s as a constant twist, end at the pose these speeds would
        reach if the translation were applied straight; removes the skew a holonomic drive gets
        when it translates and turns at once. ``omega`` is unchanged.

        ``dt`` must be > 0 s and the turn per step ``|omega * dt|`` below 2 pi (at a whole turn
        no constant twist reaches a displaced pose)."""
        dt = _finite("ChassisSpeeds.discretize", "dt", dt)
        if not dt > 0.0:
            raise InputError(f"ChassisSpeeds.discretize: dt must be finite and > 0 s, got {dt!r}")
        dtheta = self.omega * dt
        if abs(dtheta) >= _TWO_PI:
            raise InputError(
                f"ChassisSpeeds.discretize: omega * dt must be below 2 pi rad, got {dtheta!r}"
            )
        # The log of Pose2d(vx dt, vy dt, omega dt), divided by dt; the angle is not wrapped, so
        # a turn of more than pi per step keeps its sign.
        a, half = _log_coefficients(dtheta)
        vx, vy = self.vx, self.vy
        return ChassisSpeeds(a * vx + half * vy, -half * vx + a * vy, self.omega)
