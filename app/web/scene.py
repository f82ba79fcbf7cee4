"""The 3D scene: the human coloured by load, tool, workstation, floor overlays, labels, gizmos.

It only moves frames and swaps colours; no ergonomics math.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin
import trimesh
import viser

from app.pipeline import Assessment
from app.pipeline.worker_profile import human_for, resolve_worker
from app.scenario import Scenario
from app.scenario.schema import WorkerSpec
from app.workstation import builtin_mesh
from human_model import HumanModel
from human_model.kinematics import KinematicSnapshot
from human_model.meshes import segment_meshes
from human_model.transforms import rotation_to_wxyz

from .edits import DRAGGABLE_EFFECTORS, target_of
from .formatting import bucket_colour, group_loads, load_bucket
from .scene_overlays import SceneOverlays
from .viser_internals import set_node_pose, set_node_position
from .workstation_view import WorkstationView

log = logging.getLogger(__name__)

GIZMO_SCALE = 0.22
TOOL_RGB = (55, 55, 60)
COM_RGB = (220, 30, 30)
SUPPORT_RGB = (30, 90, 200)
N_LABELS = 3
"""Labels are put on this many of the most loaded joints."""


def _mesh_arrays(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(mesh.vertices, dtype=np.float32), np.asarray(mesh.faces, dtype=np.uint32)


@lru_cache(maxsize=16)
def _human_of(worker: WorkerSpec) -> HumanModel:
    """The (cached) model the pipeline uses for a worker spec."""
    return human_for(resolve_worker(worker).anthropometry)


def human_of(worker: WorkerSpec) -> HumanModel:
    """The (cached) model the scene draws for a worker spec (the same object every time)."""
    return _human_of(worker)


class DesignerScene:
    """Everything drawn in the shared 3D view.

    Args:
        server: The viser server (the scene is shared by every browser).
        studies_dir: Folder that file-based workstation meshes resolve against.
        on_select_joint: Called with a joint name when a segment is clicked.
    """

    def __init__(
        self,
        server: viser.ViserServer,
        studies_dir: Path,
        on_select_joint: Callable[[str], None],
    ) -> None:
        self.server = server
        self.studies_dir = studies_dir
        self._on_select_joint = on_select_joint
        self._lock = threading.RLock()
        self.human: HumanModel | None = None
        self._frames: dict[str, viser.FrameHandle] = {}
        self._meshes: dict[str, viser.MeshHandle] = {}
        self.buckets: dict[str, int] = {}
        """Current colour bucket of each segment (tests read it)."""
        self._tool_key: tuple | None = None
        self._tool_frame: viser.FrameHandle | None = None
        self.workstation = WorkstationView(server, studies_dir)
        """The workstation's objects and parts (and picking on them)."""
        self.overlays = SceneOverlays(server)  # missed targets, hole numbers, reach envelope
        self._labels: list[viser.LabelHandle] = []
        self.font_scale = 1.0
        self.gizmos: dict[str, viser.TransformControlsHandle] = {}
        self.dragging: set[str] = set()
        """Gizmos currently being dragged (their pose is not overwritten)."""
        self.motion_posed = False
        """True while a recorded motion poses the human (results then only recolour it)."""
        self._motion_grips: dict[str, pin.SE3] = {}
        """Effector placements of the recorded frame shown (the tool follows them)."""
        self._tool_hand: str | None = None
        scene = server.scene
        scene.set_up_direction("+z")
        server.initial_camera.position = (-0.75, -1.95, 1.7)
        server.initial_camera.look_at = (0.4, -0.05, 1.1)
        scene.add_grid("/floor/grid", width=6.0, height=6.0, plane="xy", cell_size=0.25)
        self._com = scene.add_icosphere("/floor/com", radius=0.03, color=COM_RGB)
        self._support = scene.add_line_segments(
            "/floor/support", points=np.zeros((1, 2, 3), dtype=np.float32), colors=SUPPORT_RGB
        )
        for effector in DRAGGABLE_EFFECTORS:
            self.gizmos[effector] = scene.add_transform_controls(
                f"/targets/{effector}",
                scale=GIZMO_SCALE,
                disable_rotations=True,
                disable_sliders=False,
                depth_test=False,
            )

    # ----------------------------------------------------------------- human
    def _build_human(self, human: HumanModel) -> None:
        """One frame per segment holding its mesh; a posture moves the frames only.

        A load colour change sends the mesh's new colour (a few bytes), never the mesh again.
        """
        for frame in self._frames.values():
            frame.remove()
        self._frames.clear()
        self._meshes.clear()
        self.buckets.clear()
        meshes = segment_meshes(human)
        for seg in human.segments:
            self._frames[seg.name] = self.server.scene.add_frame(
                f"/human/{seg.name}", show_axes=False
            )
            vertices, faces = _mesh_arrays(meshes[seg.name])
            handle = self.server.scene.add_mesh_simple(
                f"/human/{seg.name}/mesh",
                vertices=vertices,
                faces=faces,
                color=bucket_colour(0),
            )
            handle.on_click(self._click_callback(seg.group))
            self._meshes[seg.name] = handle
        self.human = human

    def _set_colour(self, segment: str, bucket: int) -> None:
        self._meshes[segment].color = bucket_colour(bucket)
        self.buckets[segment] = bucket

    def _click_callback(self, group: str):  # noqa: ANN202 - viser callback factory
        def callback(_event: viser.SceneNodePointerEvent) -> None:
            self._on_select_joint(group)

        return callback

    # ------------------------------------------------------------ workstation
    def _show_workstation(self, scenario: Scenario) -> list[str]:
        """Add or move the workstation meshes; returns problems (meshes that failed)."""
        return self.workstation.show(scenario)

    def _show_tool(self, scenario: Scenario, placements: dict[str, pin.SE3]) -> None:
        tool = scenario.task.tool
        key = None if tool is None or tool.builtin_mesh is None else (tool.builtin_mesh,)
        if key != self._tool_key:
            if self._tool_frame is not None:
                self._tool_frame.remove()
                self._tool_frame = None
            if key is not None and tool is not None and tool.builtin_mesh is not None:
                self._tool_frame = self.server.scene.add_frame("/tool", show_axes=False)
                vertices, faces = _mesh_arrays(builtin_mesh(tool.builtin_mesh))
                self.server.scene.add_mesh_simple(
                    "/tool/mesh", vertices=vertices, faces=faces, color=TOOL_RGB
                )
            self._tool_key = key
        self._tool_hand = tool.hand if tool is not None else None
        if self._tool_frame is not None and tool is not None:
            grip = placements[tool.hand]
            self._tool_frame.position = grip.translation
            self._tool_frame.wxyz = rotation_to_wxyz(grip.rotation)

    # ---------------------------------------------------------------- update
    def show(self, assessment: Assessment, scenario: Scenario) -> list[str]:
        """Pose, colour and annotate everything for one result (one atomic client frame).

        Returns:
            Problems to tell the user about (e.g. a workstation mesh that failed to load).
        """
        human = _human_of(scenario.worker)
        kin = assessment.kinematics
        if kin is None or kin.human is not human:
            kin = KinematicSnapshot.from_q(human, assessment.q)
        with self._lock, self.server.atomic():
            if human is not self.human:
                self._build_human(human)
            loads = group_loads(assessment.dofs)
            for seg in human.segments:
                placement = kin.frame(seg.name)
                if not self.motion_posed:
                    frame = self._frames[seg.name]
                    set_node_pose(
                        frame, placement.translation, rotation_to_wxyz(placement.rotation)
                    )
                bucket = load_bucket(loads.get(seg.group, 0.0))
                if self.buckets.get(seg.name) != bucket:
                    self._set_colour(seg.name, bucket)
            placements = {name: kin.frame(name) for name in (*DRAGGABLE_EFFECTORS, "head")}
            motion = self.motion_posed and bool(self._motion_grips)
            self._show_tool(scenario, self._motion_grips if motion else placements)
            problems = self._show_workstation(scenario)
            if not self.motion_posed:
                self._show_floor(assessment)
                self._show_labels(assessment, human, kin)
                self.overlays.show(assessment, scenario, human, kin, placements)
            for effector, gizmo in self.gizmos.items():
                if effector in self.dragging:
                    continue
                self._place_gizmo(gizmo, scenario, effector, placements[effector])
        return problems

    @staticmethod
    def _place_gizmo(
        gizmo: viser.TransformControlsHandle, scenario: Scenario, effector: str, hand: pin.SE3
    ) -> None:
        """Put a target's gizmo on it: rotate rings only for a target with an orientation."""
        target = target_of(scenario, effector)
        if target is None:
            set_node_position(gizmo, hand.translation)
            return
        oriented = target.orientation_wxyz is not None
        if gizmo.disable_rotations == oriented:
            gizmo.disable_rotations = not oriented
        wxyz = target.orientation_wxyz if target.orientation_wxyz is not None else (1.0, 0, 0, 0)
        set_node_pose(gizmo, target.position_m, wxyz)

    def pose(self, human: HumanModel, q: np.ndarray) -> None:
        """Pose the human's segments from a configuration (a recorded motion's frame).

        The caller wraps this in ``server.atomic()`` with the rest of the frame's updates.
        """
        kin = KinematicSnapshot.from_q(human, np.asarray(q, dtype=float))
        with self._lock:
            if human is not self.human:
                self._build_human(human)
            for seg in human.segments:
                placement = kin.frame(seg.name)
                frame = self._frames[seg.name]
                set_node_pose(frame, placement.translation, rotation_to_wxyz(placement.rotation))
            for label in self._labels:
                label.visible = False
            self.overlays.hide_missed()
            self._motion_grips = {name: kin.frame(name) for name in DRAGGABLE_EFFECTORS}
            if self._tool_frame is not None and self._tool_hand in self._motion_grips:
                grip = self._motion_grips[self._tool_hand]
                self._tool_frame.position = grip.translation
                self._tool_frame.wxyz = rotation_to_wxyz(grip.rotation)

    def frame_position(self, segment: str) -> tuple[float, float, float]:
        """Where a segment's frame is now (tests read it)."""
        with self._lock:
            return tuple(float(c) for c in self._frames[segment].position)  # type: ignore[return-value]

    def _show_floor(self, assessment: Assessment) -> None:
        com = assessment.balance.com_m
        self._com.position = (com[0], com[1], 0.005)
        polygon = assessment.balance.support_polygon_m
        if len(polygon) >= 2:
            pts = np.array([[p[0], p[1], 0.004] for p in polygon], dtype=np.float32)
            segments = np.stack([pts, np.roll(pts, -1, axis=0)], axis=1)
            self._support.points = segments
            self._support.colors = np.tile(
                np.array(SUPPORT_RGB, dtype=np.uint8), (segments.shape[0], 2, 1)
            )

    def _show_labels(
        self, assessment: Assessment, human: HumanModel, kin: KinematicSnapshot
    ) -> None:
        ranked = sorted(
            group_loads(assessment.dofs).items(), key=lambda item: item[1], reverse=True
        )[:N_LABELS]
        while len(self._labels) < len(ranked):
            self._labels.append(
                self.server.scene.add_label(
                    f"/labels/joint_{len(self._labels)}",
                    text="",
                    font_screen_scale=self.font_scale,
                    depth_test=False,
                )
            )
        for label, (joint, load) in zip(self._labels, ranked, strict=False):
            seg = next((s for s in human.segments if s.group == joint), None)
            if seg is None:
                label.visible = False
                continue
            placement = kin.frame(seg.name)
            set_node_position(label, placement.act(np.asarray(seg.origin_local, dtype=float)))
            label.text = f"{joint} {load * 100:.0f} %"
            label.visible = True

    def set_font_scale(self, scale: float) -> None:
        """Label size (the presentation mode makes them larger)."""
        with self._lock:
            self.font_scale = scale
            for label in self._labels:
                label.font_screen_scale = scale
