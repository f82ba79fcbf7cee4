"""Workstation panel: place objects; an import's unit, axes and parts; pick a target on a surface."""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np
import viser

from app.cad import UNIT_WORDS, UNITS
from app.scenario import Scenario
from app.workstation import MeshError, load_mesh_file

from ..edits import (
    ROTATION_AXES,
    UP_AXES,
    InvalidEditError,
    floor_offset,
    front_offset,
    tool_axis_wxyz,
    with_object_import,
    with_object_pose,
    with_object_turned,
    with_objects_moved,
    with_part_hidden,
    with_target,
    with_target_pose,
)
from ..gizmo_events import GizmoPose
from ..workstation_view import WorkstationView
from .common import EditContext, Field, set_value

NONE = "(none)"
ALL = "all objects"
GIZMO_NAME = "/placement/gizmo"
NO_PARTS = "(no parts)"
PICK_EFFECTORS = ("right_hand", "left_hand")


class WorkstationPanel:
    """The placement gizmo appears on the selected object; dragging it moves the object.

    With ``all objects`` selected the gizmo sits at their centroid and drags move every
    object by the same offset (the fuselage section and its holes move together). For one
    imported object the panel says how it was read ("read as millimetres: 1.80 x 0.73 x
    0.78 m") and changes the unit or the up axis in one click (the mesh rescales in place),
    lists its parts (hide / show), and puts it on the floor, in front of the worker, or
    turns it by 90 degrees. With "Pick target on a surface" on, a click on any workstation
    mesh moves the chosen hand's target to the point hit.

    Args:
        gui: Where to put the controls.
        scene: The shared scene (for the gizmo).
        ctx: The edit context.
        gizmo_scale: Size of the gizmo.
        view: The drawn workstation (bounds and picking).
        studies_dir: Folder that mesh files resolve against.
    """

    def __init__(
        self,
        gui: viser.GuiApi,
        scene: viser.SceneApi,
        ctx: EditContext,
        gizmo_scale: float,
        view: WorkstationView,
        studies_dir: object,
    ) -> None:
        self.ctx = ctx
        self.view = view
        self.studies_dir = studies_dir
        self._lock = threading.RLock()
        self.dragging = False
        self._drag_start: tuple[np.ndarray, Scenario] | None = None
        self.selection = gui.add_dropdown("Place object", (NONE, ALL), initial_value=NONE)
        self.info = gui.add_markdown("")
        self.import_info = gui.add_markdown("")
        self.units = gui.add_dropdown("Read as", UNITS, initial_value="mm", disabled=True)
        self.up = gui.add_dropdown("Up axis", UP_AXES, initial_value="z", disabled=True)
        self.part = gui.add_dropdown("Part", (NO_PARTS,), disabled=True)
        self.toggle_part = gui.add_button("Hide / show part", disabled=True)
        self.floor = gui.add_button("Put on the floor", disabled=True)
        self.front = gui.add_button("Place in front of the worker", disabled=True)
        self.rotate = gui.add_button_group("Rotate 90 deg about", ROTATION_AXES)
        self.pick_mode = gui.add_checkbox("Pick target on a surface", initial_value=False)
        self.pick_effector = gui.add_dropdown("Picked target", PICK_EFFECTORS)
        self.pick_normal = gui.add_checkbox(
            "Tool axis along the surface normal",
            initial_value=False,
            hint="the picked hand's tool points into the surface (drilling)",
        )
        self.pick_info = gui.add_markdown("")
        self.gizmo = scene.add_transform_controls(
            GIZMO_NAME, scale=gizmo_scale, depth_test=False, visible=False
        )
        self.selection.on_update(self._selected)
        self.gizmo.on_update(ctx.gizmo_events.wrap(self._dragged))
        # watched: a study sync (another edit's result) must not overwrite a unit or axis the
        # browser sent before this callback read it (app.web.pending)
        self.ctx.watch(Field(self.units, lambda _s: None), self._reimport)
        self.ctx.watch(Field(self.up, lambda _s: None), self._reimport)
        self.toggle_part.on_click(self._toggle_part)
        self.floor.on_click(lambda e: self._move(e, "floor"))
        self.front.on_click(lambda e: self._move(e, "front"))
        self.rotate.on_click(self._rotate)
        self.pick_mode.on_update(self._pick_mode_changed)
        view.on_click = self.surface_clicked
        self.sync(ctx.state.scenario)

    # ------------------------------------------------------------- selection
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

    def _single(self, scenario: Scenario) -> int | None:
        indices = self._indices(scenario)
        return indices[0] if len(indices) == 1 and str(self.selection.value) != ALL else None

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
            self._sync_object(scenario)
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

    def _sync_object(self, scenario: Scenario) -> None:
        """The import line, unit / axis / part inputs of the single selected object."""
        index = self._single(scenario)
        obj = None if index is None else scenario.workstation.objects[index]
        single = obj is not None
        for handle in (self.floor, self.front):
            handle.disabled = not single
        is_file = obj is not None and obj.file is not None
        self.units.disabled = not is_file
        self.up.disabled = not is_file
        if obj is None or index is None:
            self.import_info.content = ""
            self._set_parts(())
            return
        shown = self.view.shown(index)
        names = shown.part_names if shown is not None else ()
        self._set_parts(names)
        if obj.file is None:
            self.import_info.content = f"Built-in `{obj.builtin}`."
            return
        try:
            imported = load_mesh_file(
                self.studies_dir,  # type: ignore[arg-type]
                obj.file,
                obj.import_units,  # type: ignore[arg-type]
                obj.import_up,  # type: ignore[arg-type]
            )
        except MeshError as exc:
            self.import_info.content = f"Not loaded: {exc}"
            return
        self.ctx.write(self.units, imported.units)
        self.ctx.write(self.up, imported.up)
        faces = f"{imported.n_faces:,} faces"
        if shown is not None and shown.display.simplified:
            faces = f"{shown.display.shown_faces:,} of {imported.n_faces:,} faces shown"
        hidden = [p for p in obj.hidden_parts if p in imported.part_names]
        self.import_info.content = (
            f"**{imported.units_message}** ({'chosen' if obj.units != 'auto' else 'auto'}; "
            f"change it with *Read as*) · {imported.file_format}, up {imported.up} · {faces} · "
            f"{len(imported.parts)} part{'s' if len(imported.parts) != 1 else ''}"
            + (f" · hidden: {', '.join(hidden[:10])}" if hidden else "")
        )

    def _set_parts(self, names: tuple[str, ...]) -> None:
        options = names or (NO_PARTS,)
        if tuple(self.part.options) != options:
            self.part.options = options
        self.part.disabled = not names
        self.toggle_part.disabled = not names

    def refresh(self) -> None:
        """Show the current study's selection again (after the scene drew new meshes)."""
        self.sync(self.ctx.state.scenario)

    # ----------------------------------------------------------------- edits
    def _edit(
        self, event: viser.GuiEvent, edit: Callable[[Scenario], Scenario], source: str
    ) -> bool:
        try:
            changed = self.ctx.state.update(edit, source) is not None
        except InvalidEditError as exc:
            self.ctx.notify(event.client, "Not accepted", str(exc))
            self.refresh()
            return False
        self.refresh()
        return changed

    def _reimport(self, event: viser.GuiEvent) -> None:
        if self.ctx.is_syncing():
            return
        scenario = self.ctx.state.scenario
        index = self._single(scenario)
        if index is None:
            return
        obj = scenario.workstation.objects[index]
        if obj.file is None:
            return
        units, up = str(self.units.value), str(self.up.value)
        try:  # refuse a unit that makes it absurd before the study changes
            imported = load_mesh_file(self.studies_dir, obj.file, units, up)  # type: ignore[arg-type]
        except MeshError as exc:
            self.ctx.notify(event.client, "Units not changed", str(exc))
            self.refresh()
            return
        if self._edit(event, lambda s: with_object_import(s, index, units, up), "import:units"):
            self.ctx.notify_info(
                event.client,
                f"{obj.name}: {imported.units_message}",
                f"Read as {UNIT_WORDS[imported.units]}, up {imported.up}; rescaled in place.",
            )

    def _toggle_part(self, event: viser.GuiEvent) -> None:
        scenario = self.ctx.state.scenario
        index = self._single(scenario)
        part = str(self.part.value)
        if index is None or part == NO_PARTS:
            return
        hidden = part not in scenario.workstation.objects[index].hidden_parts
        self._edit(event, lambda s: with_part_hidden(s, index, part, hidden), "import:parts")

    def _move(self, event: viser.GuiEvent, where: str) -> None:
        scenario = self.ctx.state.scenario
        index = self._single(scenario)
        if index is None:
            return
        bounds = self.view.world_bounds(index, scenario.workstation.objects[index])
        if bounds is None:
            self.ctx.notify(event.client, "Not placed", "the object is not drawn yet")
            return
        low, high = bounds
        offset = floor_offset(low) if where == "floor" else front_offset(low, high)
        self._edit(event, lambda s: with_objects_moved(s, [index], offset), f"place:{where}")

    def _rotate(self, event: viser.GuiEvent) -> None:
        scenario = self.ctx.state.scenario
        index = self._single(scenario)
        if index is None:
            return
        axis = str(self.rotate.value)
        self._edit(event, lambda s: with_object_turned(s, index, axis), f"place:turn_{axis}")

    # -------------------------------------------------------------- picking
    def _pick_mode_changed(self, _event: viser.GuiEvent) -> None:
        self.pick_info.content = (
            "Click a workstation surface: the picked target goes there."
            if self.pick_mode.value
            else ""
        )

    def surface_clicked(self, event: viser.SceneNodePointerEvent) -> None:
        """A workstation mesh was clicked: in pick mode, move the chosen hand's target there."""
        if not self.pick_mode.value:
            return
        hit = self.view.pick(event.ray_origin, event.ray_direction)
        if hit is None:
            self.ctx.notify(
                event.client, "Nothing picked", "the click ray meets no visible surface"
            )
            return
        effector = str(self.pick_effector.value)
        if effector not in PICK_EFFECTORS:
            return
        try:
            if self.pick_normal.value:
                wxyz = tool_axis_wxyz(hit.normal)
                self.ctx.state.update(
                    lambda s: with_target_pose(s, effector, hit.point_m, wxyz), f"pick:{effector}"
                )
            else:
                self.ctx.state.update(
                    lambda s: with_target(s, effector, hit.point_m), f"pick:{effector}"
                )
        except InvalidEditError as exc:
            self.ctx.notify(event.client, "Target not accepted", str(exc))
            return
        x, y, z = hit.point_m
        objects = self.ctx.state.scenario.workstation.objects
        name = objects[hit.object_index].name if hit.object_index < len(objects) else "?"
        self.pick_info.content = (
            f"{effector} target at ({x:.3f}, {y:.3f}, {z:.3f}) m on {name} / {hit.part_name}."
        )

    # ----------------------------------------------------------------- drags
    def _dragged(self, event: viser.TransformControlsEvent, pose: GizmoPose) -> None:
        phase = pose.phase
        scenario = self.ctx.state.scenario
        indices = self._indices(scenario)
        if not indices:
            return
        position = np.array(pose.position_m, dtype=float)
        wxyz = pose.wxyz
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
