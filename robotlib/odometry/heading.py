"""Where an odometry's heading comes from: its dead wheels, an IMU, or both fused.

- ``wheels``: each update turns the pose by the wheels' own heading change (for two parallel
  wheels, ``(dR - dL) / track_width``). It drifts with dead-wheel slip: the two wheels slip
  independently, each millimetre of difference turns the pose by 1 mm / track_width, and the
  robot then drives on in a slightly wrong direction, so heading error becomes lateral error.
- ``imu``: the pose's heading is the IMU's, and the arc between two updates turns by the IMU's
  heading change. A gyro drifts far less than a pair of dead wheels disagrees (the reason Road
  Runner's two-wheel localiser, goBILDA's Pinpoint and SparkFun's OTOS take heading from one).
  The reading is brought forward by its age (``Imu.latency``) at the IMU's own yaw rate, so an
  IMU that sampled a few milliseconds before the loop read it does not make the pose lag in turns.
  Its turn is multiplied by ``imu_scale``, the true turn per radian the gyro reads (a MEMS gyro
  over- or under-reads every turn by a fraction of a percent; ``robotlib characterize`` measures
  it over its spins).
- ``fused``: a complementary filter. Each update turns the pose by the wheels' heading change,
  then pulls it toward the IMU's heading by ``1 - exp(-dt / fusion_time_constant)`` of the
  difference (``dt``, s, on the robot's clock): the IMU removes the wheels' slow drift, and one
  glitching IMU sample moves the pose by only that fraction of its error (5 % of it at a 10 ms
  loop with the default 0.2 s).

Resetting a source never makes the pose jump: odometry reads an IMU through ``Imu.raw_heading``
(unaffected by ``reset_heading``) and dead wheels through ``Encoder.raw_distance`` (unaffected
by ``reset``), and ``reset_pose`` re-references both.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from robotlib.clock import Clock
from robotlib.errors import InputError
from robotlib.geometry import wrap_angle
from robotlib.hardware.devices import Imu
from robotlib.validation import finite, positive

#: A heading reading (rad, CCW, any fixed origin), such as an IMU's.
HeadingReading = Callable[[], float]

WHEELS = "wheels"
IMU = "imu"
FUSED = "fused"
HEADING_SOURCES = (WHEELS, IMU, FUSED)
#: The complementary filter's default time constant (s) for ``heading: fused``.
DEFAULT_FUSION_TIME_CONSTANT = 0.2
_PI, _NEG_PI = math.pi, -math.pi


def imu_reading(imu: Imu) -> HeadingReading:
    """The heading an odometry reads from ``imu``: its raw heading (unaffected by
    ``reset_heading``) brought forward by the reading's age at the measured yaw rate (rad),
    ``Imu.projected_raw_heading``."""
    return imu.projected_raw_heading


def heading_reading(name: str, imu: Imu | HeadingReading) -> HeadingReading:
    """``imu`` as a heading reading: an ``Imu`` through ``imu_reading``, a callable as it is."""
    if isinstance(imu, Imu):
        return imu_reading(imu)
    if not callable(imu):
        raise InputError(f"{name}: imu must be an Imu or a heading supplier, got {imu!r}")
    return imu


def check_source(name: str, heading: str, has_imu: bool) -> str:
    """``heading`` if it is a known source that the odometry can use, else an ``InputError``."""
    if heading not in HEADING_SOURCES:
        raise InputError(
            f"{name}: heading must be one of {', '.join(HEADING_SOURCES)}, got {heading!r}"
        )
    if heading != WHEELS and not has_imu:
        raise InputError(f"{name}: heading {heading!r} needs an imu")
    return heading


class ImuHeading:
    """The heading change of each odometry update for the ``imu`` and ``fused`` sources.

    ``reset(heading)`` makes the current reading stand for field heading ``heading`` (rad);
    ``step(previous, wheel_dtheta)`` returns the rotation (rad) to apply this update, given the
    pose's previous heading and the wheels' own estimate of the change (used by ``fused``).

    ``imu_scale`` is the true turn per radian the sensor reads (``robotlib characterize``
    measures it): the heading is ``heading at reset + imu_scale * (the sensor's turn since)``,
    the turn summed loop by loop from the wrapped change of each reading, so a gyro that
    over-reads every turn by 0.2 % (``imu_scale`` 0.998) no longer leaves the pose 9 mrad off
    after three quarters of a lap.
    """

    __slots__ = (
        "_name", "_fused", "reading", "_time_constant", "_clock", "_scale", "_base", "_last",
        "_turned", "_last_time",
    )  # fmt: skip

    def __init__(
        self,
        name: str,
        source: str,
        read: HeadingReading,
        *,
        fusion_time_constant: float | None = None,
        clock: Clock | None = None,
        imu_scale: float = 1.0,
    ) -> None:
        if fusion_time_constant is None:
            fusion_time_constant = DEFAULT_FUSION_TIME_CONSTANT
        if source not in (IMU, FUSED):
            raise InputError(f"{name}: ImuHeading needs heading imu or fused, got {source!r}")
        self._name = name
        self._fused = source == FUSED
        #: The sensor's current reading (rad, its own origin): the ``read`` given.
        self.reading: HeadingReading = read
        self._time_constant = positive(f"{name}: fusion_time_constant", fusion_time_constant)
        self._scale = check_imu_scale(name, imu_scale)
        if clock is None:
            from robotlib.command import CommandScheduler

            clock = CommandScheduler.get_instance().clock
        self._clock: Clock = clock
        self._base = 0.0  # field heading at the reset (rad)
        self._last = 0.0  # the reading of the last reset or step (rad)
        self._turned = 0.0  # the sensor's turn since the reset (rad, unwrapped)
        self._last_time = 0.0

    @property
    def source(self) -> str:
        """``"imu"`` or ``"fused"``: how this heading uses the sensor."""
        return FUSED if self._fused else IMU

    @property
    def fusion_time_constant(self) -> float:
        """Time constant (s) of the pull toward the IMU (``fused`` only)."""
        return self._time_constant

    @property
    def imu_scale(self) -> float:
        """True turn per radian the sensor reads (1: as it reads)."""
        return self._scale

    def reset(self, heading: float) -> None:
        """Make the current reading stand for field heading ``heading`` (rad)."""
        self._last = finite(f"{self._name}: heading", self.reading())
        self._base = heading
        self._turned = 0.0
        self._last_time = self._clock.now()

    def step(self, previous: float, wheel_dtheta: float, reading: float | None) -> float:
        """The rotation (rad) from heading ``previous`` for this update, given the wheels' own
        estimate of it and the sensor's ``reading`` (rad; required, NaN refused)."""
        if reading is None:
            raise InputError(
                f"{self._name}: this odometry takes its heading from a sensor; an update from "
                "explicit readings needs the heading reading too"
            )
        if type(reading) is not float or reading - reading != 0.0:  # not a finite float
            # checked in full (and its message built) only off the every-loop path
            reading = finite(f"{self._name}: heading", reading)
        change = reading - self._last
        if not _NEG_PI < change <= _PI:
            try:
                change = wrap_angle(change)
            except InputError:
                raise self._out_of_range(reading, wheel_dtheta if self._fused else 0.0) from None
        self._last = reading
        self._turned += change
        measured = self._base + self._scale * self._turned
        if not self._fused:
            turn = measured - previous
            if _NEG_PI < turn <= _PI:  # wrapped already: wrap_angle would return it as it is
                return turn
            try:
                return wrap_angle(turn)
            except InputError:
                raise self._out_of_range(reading, 0.0) from None
        now = self._clock.now()
        dt = now - self._last_time
        self._last_time = now
        if dt <= 0.0:
            return wheel_dtheta
        gain = -math.expm1(-dt / self._time_constant)
        try:
            return wheel_dtheta + gain * wrap_angle(measured - previous - wheel_dtheta)
        except InputError:
            raise self._out_of_range(reading, wheel_dtheta) from None

    def _out_of_range(self, reading: float, wheel_dtheta: float) -> InputError:
        """The error for a reading whose difference from the pose's heading overflowed (readings
        near the float maximum), naming this odometry and the reading."""
        wheels = f" and the wheels' turn {wheel_dtheta!r} rad" if wheel_dtheta else ""
        return InputError(
            f"{self._name}: heading reading {reading!r} rad{wheels}: out of range (the "
            "difference from the pose's heading is beyond a float)"
        )


#: The ``imu_scale`` values accepted: a gyro that errs by more than 10 % is broken or misread.
IMU_SCALE_RANGE = (0.9, 1.1)


def check_imu_scale(name: str, imu_scale: object) -> float:
    """``imu_scale`` as a float in ``IMU_SCALE_RANGE``, else an ``InputError`` naming ``name``."""
    value = finite(f"{name}: imu_scale", imu_scale)
    low, high = IMU_SCALE_RANGE
    if not low <= value <= high:
        raise InputError(
            f"{name}: imu_scale must be {low:g} to {high:g} (the true turn per radian the IMU "
            f"reads), got {imu_scale!r}"
        )
    return value


def imu_heading(
    name: str,
    heading: str | None,
    imu: Imu | HeadingReading | None,
    *,
    fusion_time_constant: float | None = None,
    clock: Clock | None = None,
    imu_scale: float = 1.0,
) -> ImuHeading | None:
    """The ``ImuHeading`` of an odometry ``name`` whose heading comes from ``heading`` (default:
    ``imu`` when there is one, else ``wheels``), or None for ``wheels``; a source it cannot use
    is an ``InputError``."""
    source = check_source(name, heading or (WHEELS if imu is None else IMU), imu is not None)
    if source == WHEELS:
        if imu_scale != 1.0:
            raise InputError(f"{name}: imu_scale is for an IMU heading (heading is wheels)")
        return None
    assert imu is not None
    return ImuHeading(
        name,
        source,
        heading_reading(name, imu),
        fusion_time_constant=fusion_time_constant,
        clock=clock,
        imu_scale=imu_scale,
    )


def source_of(imu: ImuHeading | None) -> str:
    """Where an odometry's heading comes from: ``"wheels"`` without an ``ImuHeading``, else its
    ``source``."""
    return WHEELS if imu is None else imu.source


def refuse_heading(name: str, heading: float | None) -> None:
    """An ``InputError`` for a heading reading given to an odometry that uses its wheels."""
    if heading is not None:
        raise InputError(
            f"{name}: got a heading reading, but this odometry takes its heading from the wheels "
            "(construct it with imu=... to use one)"
        )
