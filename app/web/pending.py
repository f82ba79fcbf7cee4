"""Inputs a browser has changed whose callback has not read the new value yet.

viser stores a browser's value on its event loop and then runs the ``on_update`` callback in a
thread pool, which reads ``handle.value``. In between, another thread may be showing the study
in the GUI (after someone else's edit, or after the previous edit of the same input). Had that
thread written the study's value into the input, the browser's newer value would be gone
before its callback read it: the edit was lost (found by the websocket corpus on a loaded CI
machine, issue 6). So:

- the event loop records each arrival before viser stores the value, under this module's lock
  (:meth:`PendingInputs.receiving`), and the GUI sync writes only under the same lock and only
  to inputs that are not pending (:meth:`PendingInputs.write`): a check and its write can never
  straddle a browser's store;
- a callback reads the value under a per-input lock, and the input stays pending until the
  callback has finished (only the callback's own thread may write it meanwhile, to put back a
  value it refuses), so two quick values of one input are applied one after the other and
  the last one read is the newest (viser's pool may run the two callbacks in either order);
  a callback that finds every arrived value already read runs nothing: the input then holds
  what the earlier callback left (a refused value put back), which is not a browser's value
  (an input whose edit is not idempotent, such as a Posture slider that locks its joint at
  the value, would otherwise lock it at the restored angle);
- when viser stores a value and no callback will run (its browser left, or viser failed after
  storing), the input is put back to the study's value at once.

Only inputs registered with :meth:`PendingInputs.watch` are tracked (the study's inputs).
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from .viser_internals import gui_uuid

_log = logging.getLogger(__name__)

PENDING_TIMEOUT_S = 5.0
"""An input counts as pending at most this long (then the sync may write it again; a warning
is logged, as a callback queued that long means the server is overloaded)."""

MAX_EXPIRED_REMEMBERED = 10_000
"""Expired arrivals remembered so each is warned about once (bounded under a flood)."""


@dataclass(frozen=True)
class Arrival:
    """One browser value recorded for a watched input (see :meth:`PendingInputs.receiving`)."""

    uuid: str
    sequence: int
    time_s: float
    previous: Arrival | None
    """The input's arrival before this one (put back when this one stored nothing)."""


class PendingInputs:
    """Thread-safe record of watched inputs holding a value their callback has not read."""

    def __init__(self) -> None:
        self._lock = threading.RLock()
        self._watched: dict[str, Callable[[], None] | None] = {}
        """uuid -> how to put the input back to the study's value."""
        self._input_locks: dict[str, threading.RLock] = {}
        self._arrived: dict[str, Arrival] = {}
        self._consumed: dict[str, int] = {}
        self._reading: dict[str, tuple[int, int]] = {}
        """uuid -> (thread, newest sequence) of the callback reading the input now."""
        self._expired: set[int] = set()
        self._sequence = 0

    def watch(
        self,
        handle: Any,
        callback: Callable[[Any], None],
        restore: Callable[[], None] | None = None,
    ) -> None:
        """Register ``callback`` for browser updates of ``handle``.

        Args:
            handle: A viser GUI input.
            callback: Called with the event; it reads ``handle.value``.
            restore: Puts the input back to the study's value (when a stored value will
                never reach a callback).
        """
        uuid = gui_uuid(handle)
        input_lock = threading.RLock()
        with self._lock:
            self._watched[uuid] = restore
            self._input_locks[uuid] = input_lock

        def consuming(event: Any) -> None:
            if getattr(event, "client_id", None) is None:  # our own write, fired synchronously
                callback(event)
                return
            with input_lock:
                sequence = self._begin_read(uuid)
                try:
                    if sequence > self._consumed_sequence(uuid):
                        callback(event)
                    # else an earlier callback already read every value that has arrived (and
                    # may have put a refused one back): reading again would take the value it
                    # restored for a browser's
                finally:
                    self._end_read(uuid, sequence)

        handle.on_update(consuming)

    @contextlib.contextmanager
    def receiving(self, uuid: str) -> Iterator[Arrival | None]:
        """Hold the lock while viser stores a browser's value for ``uuid``.

        Yields the arrival (None for an input that is not watched). No :meth:`write` can run
        between the arrival and the store.
        """
        with self._lock:
            if uuid not in self._watched:
                yield None
                return
            self._sequence += 1
            arrival = Arrival(uuid, self._sequence, time.monotonic(), self._arrived.get(uuid))
            self._arrived[uuid] = arrival
            yield arrival

    def stored_nothing(self, arrival: Arrival) -> None:
        """Viser kept the old value and runs no callback: forget ``arrival``."""
        with self._lock:
            if self._arrived.get(arrival.uuid) is arrival:
                if arrival.previous is None:
                    del self._arrived[arrival.uuid]
                else:
                    self._arrived[arrival.uuid] = arrival.previous

    def orphaned(self, arrival: Arrival) -> None:
        """Viser stored the value but no callback will read it: put the input back."""
        with self._lock:
            self.stored_nothing(arrival)
            restore = self._watched.get(arrival.uuid)
            if restore is not None and not self.is_pending_uuid(arrival.uuid):
                restore()

    def _begin_read(self, uuid: str) -> int:
        """A callback starts: every value so far is its to read.

        Until it ends, only its own thread may write the input (to put back a refused value).
        """
        with self._lock:
            arrival = self._arrived.get(uuid)
            sequence = 0 if arrival is None else arrival.sequence
            self._reading[uuid] = (threading.get_ident(), sequence)
            return sequence

    def _consumed_sequence(self, uuid: str) -> int:
        """The newest arrival of ``uuid`` a finished callback has read (0: none)."""
        with self._lock:
            return self._consumed.get(uuid, 0)

    def _end_read(self, uuid: str, sequence: int) -> None:
        """The callback is done: the values it read are no longer pending."""
        with self._lock:
            self._reading.pop(uuid, None)
            self._consumed[uuid] = max(self._consumed.get(uuid, 0), sequence)

    def is_pending_uuid(self, uuid: str) -> bool:
        """Whether the input ``uuid`` holds a browser value no callback has read yet."""
        with self._lock:
            arrival = self._arrived.get(uuid)
            done = self._consumed.get(uuid, 0)
            reading = self._reading.get(uuid)
            if reading is not None and reading[0] == threading.get_ident():
                done = max(done, reading[1])  # the callback itself may write its input
            if arrival is None or arrival.sequence <= done:
                return False
            if time.monotonic() - arrival.time_s < PENDING_TIMEOUT_S:
                return True
            if arrival.sequence not in self._expired:
                if len(self._expired) >= MAX_EXPIRED_REMEMBERED:
                    self._expired.clear()  # at worst a warning is logged twice
                self._expired.add(arrival.sequence)
                _log.warning(
                    "A browser value for %s waited %.0f s for its callback; the GUI sync may "
                    "overwrite it now (is the server overloaded?)",
                    uuid[:40],
                    PENDING_TIMEOUT_S,
                )
            return False

    def is_pending(self, handle: Any) -> bool:
        """Whether ``handle`` holds a browser value that no callback has read yet."""
        return self.is_pending_uuid(gui_uuid(handle))

    def write(self, handle: Any, value: Any) -> bool:
        """Write ``value`` into ``handle`` unless it is pending; returns whether it was written.

        The check and the write happen under the lock :meth:`receiving` holds, so a browser's
        value cannot be stored between them.
        """
        with self._lock:
            if self.is_pending(handle):
                return False
            if handle.value != value:
                handle.value = value
            return True
