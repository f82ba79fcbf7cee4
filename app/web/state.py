"""The per-server study state: the current Scenario (immutable, replaced on every edit)."""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass

from app.scenario import Scenario

from .edits import InvalidEditError


@dataclass(frozen=True)
class Change:
    """One accepted change of the study."""

    scenario: Scenario
    """The new study."""
    version: int
    """Increases by one on every accepted change."""
    live: bool
    """True while a gizmo is being dragged (the population analysis waits for the end)."""
    source: str
    """What made the change, e.g. ``gizmo:right_hand``, ``gui:tool_mass``, ``load``."""
    previous: Scenario | None = None
    """The study before the change (None for a whole replacement: load, reset)."""


Listener = Callable[[Change], None]


class StudyState:
    """The study every browser sees and edits.

    Thread-safe: callbacks from viser's thread pool call :meth:`update`; listeners (autosave,
    the pipeline worker, GUI sync) are called in the updating thread, outside the lock, in
    version order per thread.

    Args:
        scenario: The initial study.
    """

    def __init__(self, scenario: Scenario) -> None:
        self._lock = threading.RLock()
        self._scenario = scenario
        self._version = 0
        self._listeners: list[Listener] = []
        self.selected_joint: str | None = None
        """Joint whose fatigue curve is shown (None: the most loaded)."""

    @property
    def scenario(self) -> Scenario:
        """The current study."""
        with self._lock:
            return self._scenario

    @property
    def version(self) -> int:
        """Number of accepted changes so far."""
        with self._lock:
            return self._version

    def subscribe(self, listener: Listener) -> None:
        """Call ``listener`` after every accepted change."""
        self._listeners.append(listener)

    def update(
        self, edit: Callable[[Scenario], Scenario], source: str, live: bool = False
    ) -> Change | None:
        """Apply ``edit`` to the current study; returns the change, or None if nothing changed.

        Raises:
            InvalidEditError: The edit rejected its input (the study is unchanged).
        """
        with self._lock:
            new = edit(self._scenario)
            if not isinstance(new, Scenario):
                raise InvalidEditError(f"{source}: the edit did not produce a study")
            if new == self._scenario and not (live is False and source.startswith("gizmo")):
                return None
            previous, self._scenario = self._scenario, new
            self._version += 1
            change = Change(new, self._version, live, source, previous)
        for listener in list(self._listeners):
            listener(change)
        return change

    def replace(self, scenario: Scenario, source: str) -> Change:
        """Replace the whole study (load, reset); always counts as a change."""
        with self._lock:
            self._scenario = scenario
            self._version += 1
            change = Change(scenario, self._version, False, source)
        for listener in list(self._listeners):
            listener(change)
        return change
