"""``EventLoop``: the list of trigger bindings that the scheduler polls once per run."""

from __future__ import annotations

from collections.abc import Callable


class EventLoop:
    """Callbacks polled in the order they were bound.

    A binding added while the loop is being polled takes effect from the next ``poll()``.
    """

    def __init__(self) -> None:
        self._bindings: list[Callable[[], object]] = []
        self._snapshot: tuple[Callable[[], object], ...] = ()

    def bind(self, action: Callable[[], object]) -> None:
        """Call ``action()`` on every ``poll()``."""
        self._bindings.append(action)
        self._snapshot = tuple(self._bindings)

    def poll(self) -> None:
        """Call every bound action once."""
        for action in self._snapshot:
            action()

    def clear(self) -> None:
        """Forget every binding."""
        self._bindings.clear()
        self._snapshot = ()

    def __len__(self) -> int:
        return len(self._bindings)
