"""Workstation panel: pick an object (or all of them) and place it with one gizmo."""

from __future__ import annotations

import threading

import numpy as np
import viser

from app.scenario import Scenario

from ..edits import InvalidEditError, with_object_pose, with_objects_moved
from .common import EditContext, set_value

NONE = "(none)"
ALL = "all objects"
GIZMO_NAME = "/placement/gizmo"


class WorkstationPanel:
    """The placement gizmo appears on the selected object; dragging it moves the object.

    With ``all objects`` selected the gizmo sits at their centroid and drags move every
    object by the same offset (the fuselage section and its holes move together).

    Args:
        gui: Where to put the selector.
        scene: The shared scene (for the gizmo).
        ctx: The edit context.
        gizmo_scale: Size of the gizmo.
    """

    def __init__(
        self, gui: viser.GuiApi, scene: viser.SceneApi, ctx: EditContext, gizmo_scale: float
    ) -> None:
        self.ctx = ctx
        self._lock = threading.RLock()
        self.dragging = False
        self._drag_start: tuple[np.ndarray, Scenario] | None = None
        self.selection = gui.add_dropdown("Place object", (NONE, ALL), initial_value=NONE)
        self.info = gui.add_markdown("")
        self.gizmo = scene.add_transform_controls(
            GIZMO_NAME, scale=gizmo_scale, depth_test=False, visible=False
        )
        self.selection.on_update(self._selected)
        self.gizmo.on_update(self._dragged)
        self.sync(ctx.state.scenario)

    def _selected(self, _event: viser.GuiEvent) -> None:
        if not self.ctx.is_syncing():  # our own writes fire this callback too
            self.sync(self.ctx.state.scenario)

    def select(self, name: str) -> None:
        """Select an object by name (e.g. a newly imported mesh)."""
        self.sync(self.ctx.state.scenario, select=name)

    def _indices(self, scenario: Scenario) -> list[int]:
        value = str(self.selection.value)
        names = [o.name for o in scenario.workstation.objects]
        if value == ALL:
            return list(range(len(names)))
        return [names.index(value)] if value in names else []

    def sync(self, scenario: Scenario, select: str | None = None) -> None:
        """Refresh the selector and put the gizmo on the selection (not while dragging)."""
        objects = scenario.workstation.objects
        options = (NONE, ALL, *(o.name for o in objects)) if objects else (NONE,)
        with self._lock, self.ctx.syncing():
            if tuple(self.selection.options) != options:
                self.selection.options = options
            if select is not None and select in options:
                set_value(self.selection, select)
            if str(self.selection.value) not in options:
                set_value(self.selection, NONE)
            indices = self._indices(scenario)
            self.gizmo.visible = bool(indices)
            if not indices:
                self.info.content = "Pick an object to place it with the gizmo."
                return
            if self.dragging:
                return
            points = np.array([objects[i].position_m for i in indices], dtype=float)
            centre = points.mean(axis=0)
            self.gizmo.position = centre
            self.gizmo.wxyz = (
                objects[indices[0]].orientation_wxyz if len(indices) == 1 else (1.0, 0.0, 0.0, 0.0)
            )
            self.info.content = (
                f"At ({centre[0]:.2f}, {centre[1]:.2f}, {centre[2]:.2f}) m; drag the gizmo "
                + ("(moves every object together)." if len(indices) > 1 else "to move it.")
            )

    def _dragged(self, event: viser.TransformControlsEvent) -> None:
        phase = getattr(event, "phase", "update")
        scenario = self.ctx.state.scenario
        indices = self._indices(scenario)
        if not indices:
            return
        position = np.array(self.gizmo.position, dtype=float)
        wxyz = tuple(float(c) for c in self.gizmo.wxyz)
        with self._lock:
            if phase == "start" or self._drag_start is None:
                self.dragging = True
                self._drag_start = (position, scenario)
            start_position, start_scenario = self._drag_start
            if phase == "end":
                self.dragging = False
                self._drag_start = None
        delta = tuple(float(c) for c in position - start_position)
        if len(indices) == 1:
            index = indices[0]

            def edit(s: Scenario) -> Scenario:
                return with_object_pose(s, index, tuple(position), wxyz)
        else:

            def edit(s: Scenario) -> Scenario:
                moved = with_objects_moved(start_scenario, indices, delta)
                return s.model_copy(update={"workstation": moved.workstation})

        try:
            self.ctx.state.update(edit, "gizmo:placement", live=phase != "end")
        except InvalidEditError as exc:
            self.ctx.notify(event.client, "Placement not accepted", str(exc))
        if phase == "end":
            self.sync(self.ctx.state.scenario)
