"""Gizmo drags handled one at a time, in the order the browser sent them.

viser runs a plain (synchronous) ``on_update`` callback on a 32-thread pool, so the
callbacks of one drag (start, updates, end) can run at the same time and finish in any
order: an early update that read the pose ``(1.0, 0.5, 0.2)`` can write it after the drag's
end wrote the final pose, and the object stays where the drag began. The wrapper here is a
coroutine, which viser awaits in message order on its event loop; it copies the pose the
message carried and queues the work behind the browser's earlier callbacks
(:class:`app.web.ordered_callbacks.CallbacksInOrder`, the queue its GUI edits join too), so the
edits land in the order sent, between the GUI edits sent before and after them. An
update for a gizmo with a newer event already queued is skipped (the newer one carries a
newer pose); start and end are never skipped.
"""

from __future__ import annotations

import itertools
import logging
import threading
from collections.abc import Callable, Coroutine
from dataclasses import dataclass
from typing import Any

import viser

from .ordered_callbacks import CallbacksInOrder

LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class GizmoPose:
    """The pose one gizmo message carried.

    Attributes:
        position_m: Position in the scene frame (m).
        wxyz: Orientation quaternion (w, x, y, z).
        phase: ``"start"``, ``"update"`` or ``"end"`` of the drag.
    """

    position_m: tuple[float, float, float]
    wxyz: tuple[float, float, float, float]
    phase: str


GizmoCallback = Callable[[viser.TransformControlsEvent, GizmoPose], None]


class OrderedGizmoEvents:
    """Runs gizmo callbacks in message order, in each browser's queue (see the module doc).

    Args:
        callbacks: The queues viser's callbacks run in.
    """

    def __init__(self, callbacks: CallbacksInOrder) -> None:
        self._callbacks = callbacks
        self._sequence = itertools.count()
        self._newest: dict[str, int] = {}
        self._sent: dict[str, GizmoPose] = {}
        """Per gizmo, the pose of the current drag's last update (see :meth:`_with_sent_pose`)."""
        self._lock = threading.Lock()

    def wrap(
        self, callback: GizmoCallback
    ) -> Callable[[viser.TransformControlsEvent], Coroutine[Any, Any, None]]:
        """The coroutine to register with ``handle.on_update`` for ``callback``."""

        async def on_event(event: viser.TransformControlsEvent) -> None:
            handle = event.target
            x, y, z = (float(c) for c in handle.position)
            w, qx, qy, qz = (float(c) for c in handle.wxyz)
            phase = str(getattr(event, "phase", "update"))
            pose = GizmoPose((x, y, z), (w, qx, qy, qz), phase)
            key = str(handle.name)
            with self._lock:
                sequence = next(self._sequence)
                self._newest[key] = sequence
                pose = self._with_sent_pose(key, pose)
            queue = (
                "server" if event.client_id is None else self._callbacks.client_key(event.client_id)
            )
            try:
                self._callbacks.submit_in_order(
                    queue, self._run, callback, event, pose, key, sequence
                )
            except RuntimeError:  # the app stopped; late messages are dropped
                return

        return on_event

    def _with_sent_pose(self, key: str, pose: GizmoPose) -> GizmoPose:
        """The pose a drag's end stands for: the browser's last update, not the handle's now.

        viser's drag-end message carries no pose, so the handle's is read; a study sync on
        another thread may have written the handle since the last update (the object or
        target it shows, before the drag's own edit landed), and the drag would then end
        where it started. Called under the lock, in message order.
        """
        if pose.phase == "update":
            self._sent[key] = pose
            return pose
        last = self._sent.pop(key, None)
        if pose.phase == "end" and last is not None:
            return GizmoPose(last.position_m, last.wxyz, "end")
        return pose

    def _run(
        self,
        callback: GizmoCallback,
        event: viser.TransformControlsEvent,
        pose: GizmoPose,
        key: str,
        sequence: int,
    ) -> None:
        with self._lock:
            superseded = self._newest.get(key) != sequence
        if superseded and pose.phase == "update":
            return
        try:
            callback(event, pose)
        except Exception:  # one failing drag must not stop the queue
            LOG.exception("gizmo callback for %s failed", key)
