"""``Gamepad``: the state of one driver controller, filled by a joystick backend or a test."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import ClassVar


@dataclass
class Gamepad:
    """Sticks, triggers and buttons of an FTC-style controller.

    Sticks are in [-1, 1] with the FTC SDK's signs (and the browser Gamepad API's):
    ``*_stick_y`` is **-1 pushed up** (away from the driver) and +1 pulled down; ``*_stick_x``
    is -1 pushed left and +1 pushed right. So FTC code ports as written: forward is
    ``-gamepad1.left_stick_y``; in robotlib's frame (+y left, counter-clockwise positive) left
    is ``-gamepad1.left_stick_x`` and a counter-clockwise turn ``-gamepad1.right_stick_x``.
    Triggers are in [0, 1]. Buttons are booleans; a
    ``robotlib.command.GamepadButton(gamepad, "a")`` turns one into a ``Trigger``.
    """

    #: The button names a ``Gamepad`` has (what ``GamepadButton`` accepts).
    BUTTONS: ClassVar[tuple[str, ...]] = (
        "a", "b", "x", "y", "left_bumper", "right_bumper",
        "dpad_up", "dpad_down", "dpad_left", "dpad_right",
        "start", "back", "guide", "left_stick_button", "right_stick_button",
    )  # fmt: skip

    left_stick_x: float = 0.0
    left_stick_y: float = 0.0
    right_stick_x: float = 0.0
    right_stick_y: float = 0.0
    left_trigger: float = 0.0
    right_trigger: float = 0.0
    a: bool = False
    b: bool = False
    x: bool = False
    y: bool = False
    left_bumper: bool = False
    right_bumper: bool = False
    dpad_up: bool = False
    dpad_down: bool = False
    dpad_left: bool = False
    dpad_right: bool = False
    start: bool = False
    back: bool = False
    guide: bool = False
    left_stick_button: bool = False
    right_stick_button: bool = False

    #: False while every input has stayed at rest since the last check that found them so:
    #: the runner asks every loop whether a pad is used, and a pad nobody touches (a run with
    #: no driver) then costs one attribute read instead of twenty-one. Not a dataclass field.
    _touched: ClassVar[bool] = False

    def __setattr__(self, name: str, value: object) -> None:
        object.__setattr__(self, name, value)
        if value:
            object.__setattr__(self, "_touched", True)

    def is_idle(self) -> bool:
        """True when every stick and trigger is at 0 and no button is pressed (FTC's
        ``atRest()`` looks at the sticks and triggers only). The run log takes a gamepad's
        columns from the first loop it is not idle."""
        if not self._touched:
            return True
        idle = not (
            self.left_stick_x or self.left_stick_y or self.right_stick_x or self.right_stick_y
            or self.left_trigger or self.right_trigger
            or self.a or self.b or self.x or self.y or self.left_bumper or self.right_bumper
            or self.dpad_up or self.dpad_down or self.dpad_left or self.dpad_right
            or self.start or self.back or self.guide
            or self.left_stick_button or self.right_stick_button
        )  # fmt: skip
        if idle:
            object.__setattr__(self, "_touched", False)
        return idle

    def reset(self) -> None:
        """Release every button and centre every stick."""
        for item in fields(self):
            setattr(self, item.name, item.default)
