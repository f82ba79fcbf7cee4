"""The junction holes' numbers and the hole being drilled, in the 3D scene.

Every other hole (odd numbers) gets a small label beside it, offset along the fuselage axis
so it does not cover the hole; the hole being drilled (:func:`app.junction_holes.drilled_hole`,
the hole nearest the drill's bit tip) gets a bright ring on the worker's side of the skin and
the label ``<n> · drilling``, even when its number is even. Only what changed is sent.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import trimesh
import viser

from app.drill_mesh import drill_tip_world_m
from app.junction_holes import (
    HOLE_RADIUS_M,
    SKIN_THICKNESS_M,
    drilled_hole,
    hole_normals_local,
    hole_numbers,
    hole_positions_local,
    to_world,
)
from app.scenario import Scenario
from app.scenario.schema import MeshObjectSpec
from human_model.transforms import rotation_to_wxyz, wxyz_to_rotation

HOLES_BUILTIN = "fuselage_junction_holes"
DRILL_BUILTIN = "drill"
LABEL_OFFSET_M = (0.0, -0.025, 0.0)
"""Where a hole's label sits from the hole, in the fuselage frame (along its axis, toward the
default camera), metres."""
LABEL_PROUD_M = 0.01
"""Labels sit this far out of the skin's worker-side face (so the skin does not hide them)."""
LABEL_FONT_SCALE = 0.85
DRILLED_RGB = (255, 120, 0)
DRILLED_RING_PROUD_M = 0.006
"""The drilled-hole ring sits this far out of the skin's worker-side face, metres."""


def holes_object(scenario: Scenario) -> MeshObjectSpec | None:
    """The first workstation object drawing the built-in junction holes (None: there is none)."""
    return next((o for o in scenario.workstation.objects if o.builtin == HOLES_BUILTIN), None)


def labelled(number: int, drilled: bool) -> bool:
    """Whether hole ``number`` gets a label: odd numbers, and the hole being drilled."""
    return drilled or number % 2 == 1


def label_text(number: int, drilled: bool) -> str:
    """A hole's label: its number, and ``drilling`` beside the hole being drilled."""
    return f"{number} · drilling" if drilled else str(number)


def _ring_mesh() -> tuple[np.ndarray, np.ndarray]:
    ring = trimesh.creation.annulus(
        r_min=HOLE_RADIUS_M * 1.15, r_max=HOLE_RADIUS_M * 2.0, height=0.004, sections=24
    )
    return np.asarray(ring.vertices, dtype=np.float32), np.asarray(ring.faces, dtype=np.uint32)


class JunctionHolesView:
    """Hole number labels and the drilled-hole ring.

    Args:
        scene: The viser scene (shared by every browser).
    """

    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self.labels: list[viser.LabelHandle] = []
        vertices, faces = _ring_mesh()
        self.ring = scene.add_mesh_simple(
            "/overlays/holes/drilled",
            vertices=vertices,
            faces=faces,
            color=DRILLED_RGB,
            visible=False,
        )
        self.drilled: int | None = None
        """Index of the hole being drilled (None: none); tests read it."""
        self._pose_key: tuple | None = None
        self._stale = True
        """The labels were (re)placed: write their visibility and text again."""
        self._holes_world = np.zeros((0, 3))
        self._normals_world = np.zeros((0, 3))

    def _place(self, obj: MeshObjectSpec) -> None:
        """Put one label beside each hole (created once) for the object's pose."""
        rotation = wxyz_to_rotation(np.asarray(obj.orientation_wxyz, dtype=float))
        local = hole_positions_local()
        self._holes_world = to_world(local, rotation, obj.position_m, obj.scale)
        self._normals_world = hole_normals_local() @ rotation.T
        out = (SKIN_THICKNESS_M + LABEL_PROUD_M) * hole_normals_local()
        spots = to_world(
            local + out + np.asarray(LABEL_OFFSET_M), rotation, obj.position_m, obj.scale
        )
        for k, number in enumerate(hole_numbers()):
            if k == len(self.labels):
                self.labels.append(
                    self.scene.add_label(
                        f"/overlays/holes/label_{number}",
                        text=str(number),
                        font_screen_scale=LABEL_FONT_SCALE,
                        depth_test=False,  # a billboard at a grazing angle dips into the skin
                        anchor="center-right",
                    )
                )
            self.labels[k].position = spots[k]

    def show(self, scenario: Scenario, placements: dict[str, pin.SE3]) -> None:
        """Label the holes and ring the one being drilled (hidden without holes or drill)."""
        obj = holes_object(scenario)
        if obj is None:
            self._hide()
            return
        key = (obj.position_m, obj.orientation_wxyz, obj.scale)
        if key != self._pose_key:
            self._place(obj)
            self._pose_key = key
            self._stale = True
        tool = scenario.task.tool
        drilled = None
        if tool is not None and tool.builtin_mesh == DRILL_BUILTIN and tool.hand in placements:
            grip = placements[tool.hand]
            drilled = drilled_hole(
                self._holes_world, drill_tip_world_m(grip.rotation, grip.translation)
            )
        if drilled != self.drilled or self._stale:
            self._set_drilled(drilled)

    def _hide(self) -> None:
        for label in self.labels:
            if label.visible:
                label.visible = False
        if self.ring.visible:
            self.ring.visible = False
        self.drilled = None
        self._pose_key = None

    def _set_drilled(self, drilled: int | None) -> None:
        """Write the labels' visibility and text and the ring's pose for ``drilled``."""
        self.drilled = drilled
        self._stale = False
        for k, number in enumerate(hole_numbers()):
            label = self.labels[k]
            visible = labelled(number, k == drilled)
            if label.visible != visible:
                label.visible = visible
            text = label_text(number, k == drilled)
            if label.text != text:
                label.text = text
        if drilled is None:
            self.ring.visible = False
            return
        normal = self._normals_world[drilled]
        proud = SKIN_THICKNESS_M + DRILLED_RING_PROUD_M
        self.ring.position = self._holes_world[drilled] + proud * normal
        self.ring.wxyz = rotation_to_wxyz(trimesh.geometry.align_vectors([0, 0, 1], normal)[:3, :3])
        self.ring.visible = True
