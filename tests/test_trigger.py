"""Trigger bindings, composition, debounce and GamepadButton."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import pytest

from robotlib.clock import SimClock
from robotlib.command import (
    Command,
    CommandError,
    CommandScheduler,
    Debouncer,
    DebounceType,
    EventLoop,
    GamepadButton,
    Subsystem,
    Trigger,
)


class Counting(Command):
    """Counts initialize / execute / end calls; runs until cancelled (or finish_after executes)."""

    def __init__(self, *requirements: Subsystem, finish_after: int | None = None) -> None:
        self.add_requirements(*requirements)
        self.inits = self.executes = 0
        self.ends: list[bool] = []
        self.finish_after = finish_after
        self._run_executes = 0

    def initialize(self) -> None:
        self.inits += 1
        self._run_executes = 0

    def execute(self) -> None:
        self.executes += 1
        self._run_executes += 1

    def is_finished(self) -> bool:
        return self.finish_after is not None and self._run_executes >= self.finish_after

    def end(self, interrupted: bool) -> None:
        self.ends.append(interrupted)


class Button:
    """A settable condition."""

    def __init__(self) -> None:
        self.pressed = False

    def __call__(self) -> bool:
        return self.pressed


@pytest.fixture
def scheduler() -> CommandScheduler:
    return CommandScheduler.get_instance()


@pytest.fixture
def button() -> Button:
    return Button()


def press_sequence(scheduler: CommandScheduler, button: Button, states: str) -> None:
    """Run the scheduler once per character: '1' pressed, '0' released."""
    for state in states:
        button.pressed = state == "1"
        scheduler.run()


# ---------------------------------------------------------------------------------- edges


def test_on_true_fires_once_per_rising_edge(scheduler, button):
    cmd = Counting(finish_after=1)
    Trigger(button).on_true(cmd)
    press_sequence(scheduler, button, "0111001101")
    assert cmd.inits == 3


def test_on_true_does_not_fire_for_a_condition_already_true_at_binding(scheduler, button):
    button.pressed = True
    cmd = Counting(finish_after=1)
    Trigger(button).on_true(cmd)
    press_sequence(scheduler, button, "11")
    assert cmd.inits == 0
    press_sequence(scheduler, button, "01")
    assert cmd.inits == 1


def test_on_true_command_executes_in_the_same_run(scheduler, button):
    cmd = Counting()
    Trigger(button).on_true(cmd)
    press_sequence(scheduler, button, "1")
    assert cmd.inits == 1 and cmd.executes == 1


def test_on_true_does_not_cancel_on_release(scheduler, button):
    cmd = Counting()
    Trigger(button).on_true(cmd)
    press_sequence(scheduler, button, "100")
    assert cmd.is_scheduled() and cmd.ends == []


def test_on_false_fires_on_falling_edges(scheduler, button):
    cmd = Counting(finish_after=1)
    Trigger(button).on_false(cmd)
    press_sequence(scheduler, button, "0110100")
    assert cmd.inits == 2


def test_while_true_schedules_on_press_and_cancels_on_release(scheduler, button):
    cmd = Counting()
    Trigger(button).while_true(cmd)
    press_sequence(scheduler, button, "011")
    assert cmd.is_scheduled() and cmd.inits == 1 and cmd.executes == 2
    press_sequence(scheduler, button, "0")
    assert not cmd.is_scheduled() and cmd.ends == [True]
    press_sequence(scheduler, button, "10")
    assert cmd.inits == 2 and cmd.ends == [True, True]


def test_while_true_does_not_restart_a_command_that_finished_while_held(scheduler, button):
    cmd = Counting(finish_after=1)
    Trigger(button).while_true(cmd)
    press_sequence(scheduler, button, "1111")
    assert cmd.inits == 1 and cmd.ends == [False]
    press_sequence(scheduler, button, "0")
    assert cmd.ends == [False]


def test_while_false_is_the_mirror_image(scheduler, button):
    button.pressed = True
    cmd = Counting()
    Trigger(button).while_false(cmd)
    press_sequence(scheduler, button, "00")
    assert cmd.is_scheduled() and cmd.inits == 1
    press_sequence(scheduler, button, "1")
    assert not cmd.is_scheduled() and cmd.ends == [True]


def test_toggle_on_true_alternates_schedule_and_cancel(scheduler, button):
    cmd = Counting()
    Trigger(button).toggle_on_true(cmd)
    press_sequence(scheduler, button, "110")
    assert cmd.is_scheduled()
    press_sequence(scheduler, button, "10")
    assert not cmd.is_scheduled() and cmd.ends == [True]
    press_sequence(scheduler, button, "1")
    assert cmd.is_scheduled() and cmd.inits == 2


def test_toggle_on_false(scheduler, button):
    cmd = Counting()
    Trigger(button).toggle_on_false(cmd)
    press_sequence(scheduler, button, "10")
    assert cmd.is_scheduled()
    press_sequence(scheduler, button, "10")
    assert not cmd.is_scheduled()


def test_bindings_chain_and_run_in_binding_order(scheduler, button):
    order = []

    class Named(Counting):
        def __init__(self, name):
            super().__init__(finish_after=1)
            self.name = name

        def initialize(self):
            order.append(self.name)

    trigger = Trigger(button)
    assert trigger.on_true(Named("first")).on_true(Named("second")) is trigger
    press_sequence(scheduler, button, "1")
    assert order == ["first", "second"]


def test_trigger_can_interrupt_a_default_command(scheduler, button):
    class Arm(Subsystem):
        pass

    arm = Arm()
    default, held = Counting(arm), Counting(arm)
    arm.set_default_command(default)
    Trigger(button).while_true(held)
    press_sequence(scheduler, button, "0")
    assert default.is_scheduled()
    press_sequence(scheduler, button, "1")
    assert held.is_scheduled() and default.ends == [True]
    press_sequence(scheduler, button, "0")
    assert default.is_scheduled() and default.inits == 2


def test_bindings_are_forgotten_on_reset(scheduler, button):
    cmd = Counting()
    Trigger(button).on_true(cmd)
    CommandScheduler.reset_instance()
    press_sequence(CommandScheduler.get_instance(), button, "01")
    assert cmd.inits == 0


def test_binding_added_while_polling_takes_effect_next_poll(scheduler, button):
    late = Counting()
    trigger = Trigger(button)
    loop = scheduler.get_default_button_loop()
    loop.bind(lambda: trigger.while_true(late) if len(loop) == 1 else None)
    press_sequence(scheduler, button, "0")
    assert len(loop) == 2
    press_sequence(scheduler, button, "1")
    assert late.is_scheduled()


def test_custom_event_loop(scheduler, button):
    loop = EventLoop()
    cmd = Counting()
    Trigger(button, loop=loop).on_true(cmd)
    press_sequence(scheduler, button, "01")
    assert cmd.inits == 0  # the scheduler polls its default loop, not this one
    button.pressed = False
    loop.poll()
    button.pressed = True
    loop.poll()
    assert cmd.inits == 1
    scheduler.set_active_button_loop(loop)
    assert scheduler.get_active_button_loop() is loop


def test_trigger_rejects_bad_arguments():
    with pytest.raises(CommandError, match="callable"):
        Trigger(True)
    with pytest.raises(CommandError, match="Command"):
        Trigger(lambda: True).on_true(lambda: None)


# ---------------------------------------------------------------------------- composition


@pytest.mark.parametrize(
    ("a", "b", "and_", "or_"),
    [(False, False, False, False), (True, False, False, True), (True, True, True, True)],
)
def test_and_or_negate(a, b, and_, or_):
    ta, tb = Trigger(lambda: a), Trigger(lambda: b)
    assert ta.and_(tb).get() is and_ and (ta & tb).get() is and_
    assert ta.or_(tb).get() is or_ and (ta | tb).get() is or_
    assert tb.and_(ta).get() is and_
    assert ta.negate().get() is (not a) and (~ta)() is (not a)
    assert ta.and_(lambda: b).get() is and_


def test_combined_trigger_binds_like_any_other(scheduler, button):
    other = Button()
    cmd = Counting(finish_after=1)
    (Trigger(button) & Trigger(other)).on_true(cmd)
    button.pressed = True
    scheduler.run()
    assert cmd.inits == 0
    other.pressed = True
    scheduler.run()
    assert cmd.inits == 1


# ------------------------------------------------------------------------------- debounce


def test_debounce_delays_the_rising_edge_on_sim_clock(scheduler, sim_clock, button):
    cmd = Counting()
    Trigger(button).debounce(0.1).while_true(cmd)
    press_sequence(scheduler, button, "0")
    button.pressed = True
    for _ in range(4):  # 0.08 s held: not yet
        sim_clock.advance(0.02)
        scheduler.run()
    assert not cmd.is_scheduled()
    sim_clock.advance(0.02)  # 0.10 s held
    scheduler.run()
    assert cmd.is_scheduled()
    button.pressed = False  # the falling edge passes at once
    sim_clock.advance(0.02)
    scheduler.run()
    assert not cmd.is_scheduled()


def test_debounce_ignores_a_short_glitch(scheduler, sim_clock, button):
    cmd = Counting()
    Trigger(button).debounce(0.1).on_true(cmd)
    for state in "0110110000":
        button.pressed = state == "1"
        sim_clock.advance(0.03)
        scheduler.run()
    assert cmd.inits == 0


def test_debounce_with_an_explicit_clock(scheduler, sim_clock):
    own = SimClock()
    trigger = Trigger(lambda: True).debounce(1.0, clock=own)
    assert trigger.get() is False
    sim_clock.advance(5.0)
    assert trigger.get() is False
    own.advance(1.0)
    assert trigger.get() is True


def test_debouncer_kinds():
    clock = SimClock()
    falling = Debouncer(0.5, DebounceType.FALLING, clock)
    assert falling.calculate(True) is True
    assert falling.calculate(False) is True
    clock.advance(0.5)
    assert falling.calculate(False) is False
    assert falling.calculate(True) is True  # rising passes at once

    both = Debouncer(0.5, DebounceType.BOTH, clock)
    assert both.calculate(True) is False
    clock.advance(0.5)
    assert both.calculate(True) is True
    assert both.calculate(False) is True
    clock.advance(0.4)
    assert both.calculate(False) is True
    clock.advance(0.1)
    assert both.calculate(False) is False


def test_zero_debounce_passes_everything():
    clock = SimClock()
    debouncer = Debouncer(0.0, clock=clock)
    assert [debouncer.calculate(v) for v in (True, False, True)] == [True, False, True]


def test_debounce_rejects_bad_arguments():
    with pytest.raises(CommandError, match="seconds"):
        Trigger(lambda: True).debounce(-1.0)
    with pytest.raises(CommandError, match="DebounceType"):
        Debouncer(1.0, "rising")


# -------------------------------------------------------------------------- GamepadButton


@dataclass
class Pad:
    BUTTONS: ClassVar[tuple[str, ...]] = ("a", "b", "dpad_up")
    a: bool = False
    b: bool = False
    dpad_up: bool = False
    left_stick_x: float = 0.0


class LoosePad:
    def __init__(self) -> None:
        self.a = False
        self.x = False


def test_gamepad_button_follows_the_attribute(scheduler):
    pad = Pad()
    cmd = Counting(finish_after=1)
    button = GamepadButton(pad, "a")
    assert isinstance(button, Trigger) and button.button == "a"
    button.on_true(cmd)
    scheduler.run()
    pad.a = True
    assert button.get() is True
    scheduler.run()
    assert cmd.inits == 1


def test_gamepad_button_unknown_name_lists_valid_buttons():
    with pytest.raises(CommandError, match="'z'.*a, b, dpad_up"):
        GamepadButton(Pad(), "z")
    with pytest.raises(CommandError, match="valid buttons"):
        GamepadButton(Pad(), "left_stick_x")  # not in BUTTONS


def test_gamepad_button_without_buttons_tuple_uses_hasattr():
    pad = LoosePad()
    assert GamepadButton(pad, "x").get() is False
    with pytest.raises(CommandError, match="'y'.*a, x"):
        GamepadButton(pad, "y")
    with pytest.raises(CommandError):
        GamepadButton(pad, 3)


def test_gamepad_buttons_combine(scheduler):
    pad = Pad()
    chord = GamepadButton(pad, "a") & ~GamepadButton(pad, "b")
    pad.a = True
    assert chord.get()
    pad.b = True
    assert not chord.get()
