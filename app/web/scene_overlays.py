"""Overlays drawn for each result: missed targets, hole numbers, the reach envelope.

A missed target gets a line from the hand to it and the distance left; the junction holes
get their numbers and the hole being drilled its ring; the reach envelope is optional.

:class:`SceneOverlays` is called once per shown result from
:meth:`app.web.scene.DesignerScene.show`, inside its atomic update.
"""

from __future__ import annotations

import threading

import numpy as np
import pinocchio as pin
import viser

from app.pipeline import Assessment
from app.pipeline.assessment import UNREACHED_M
from app.scenario import Scenario
from human_model import HumanModel
from human_model.kinematics import KinematicSnapshot

from .junction_view import JunctionHolesView
from .reach_view import ReachEnvelopeView
from .viser_internals import set_node_position

UNREACHED_RGB = (225, 30, 30)
UNREACHED_LINE_PX = 5.0
TARGET_MARK_RADIUS_M = 0.025
"""A red ball marks the missed target (the line can run inside the held tool)."""


def unreached_m(assessment: Assessment) -> dict[str, float]:
    """Targets the assessed posture misses by more than ``UNREACHED_M``: name to distance, m.

    The IK's remaining position error per target (none for a stored posture, which has no
    targets to meet).
    """
    residuals = assessment.posture.residuals or {}
    return {
        name: float(r.position_m)
        for name, r in residuals.items()
        if r.role == "target" and r.position_m > UNREACHED_M
    }


def distance_text(distance_m: float) -> str:
    """The label of a missed target: ``"<n> mm out of reach"`` (centimetres from 1 m up)."""
    if distance_m >= 1.0:
        return f"{distance_m * 100:.0f} cm out of reach"
    return f"{distance_m * 1000:.0f} mm out of reach"


class UnreachedLine:
    """A missed target: a line from the effector to it, a ball on it, the distance left.

    Args:
        scene: The viser scene.
        effector: The effector's name (``right_hand``, ...).
    """

    def __init__(self, scene: viser.SceneApi, effector: str) -> None:
        root = f"/overlays/unreached/{effector}"
        self.line = scene.add_line_segments(
            f"{root}/line",
            points=np.zeros((1, 2, 3), dtype=np.float32),
            colors=UNREACHED_RGB,
            thickness=UNREACHED_LINE_PX,
            thickness_units="screen",
            visible=False,
        )
        self.mark = scene.add_icosphere(
            f"{root}/target", radius=TARGET_MARK_RADIUS_M, color=UNREACHED_RGB, visible=False
        )
        self.label = scene.add_label(
            f"{root}/distance",
            text="",
            font_screen_scale=1.0,
            depth_test=False,
            anchor="center-left",
            visible=False,
        )

    def show(self, hand_m: np.ndarray, target_m: np.ndarray, distance_m: float) -> None:
        """Draw the line ``hand -> target`` and its label."""
        self.line.points = np.array([[hand_m, target_m]], dtype=np.float32)
        set_node_position(self.label, 0.5 * (hand_m + target_m))
        set_node_position(self.mark, target_m)
        text = distance_text(distance_m)
        if self.label.text != text:
            self.label.text = text
        if not self.line.visible:
            self.line.visible = True
            self.label.visible = True
            self.mark.visible = True

    def hide(self) -> None:
        """Hide the line and the label."""
        if self.line.visible:
            self.line.visible = False
            self.label.visible = False
            self.mark.visible = False


class SceneOverlays:
    """Missed-target lines, hole numbers and the drilled hole, and the reach envelope.

    Args:
        server: The viser server (the overlays are in the shared scene).
    """

    def __init__(self, server: viser.ViserServer) -> None:
        self.scene = server.scene
        self._lock = threading.RLock()
        self.lines: dict[str, UnreachedLine] = {}
        """One per effector that has had a target (tests read them)."""
        self.holes = JunctionHolesView(server.scene)
        self.reach = ReachEnvelopeView(server.scene)
        self.placements: dict[str, pin.SE3] = {}
        """The effector placements of the newest result shown (the View panel reads them)."""

    def show(
        self,
        assessment: Assessment,
        scenario: Scenario,
        human: HumanModel,
        kin: KinematicSnapshot,
        placements: dict[str, pin.SE3],
    ) -> None:
        """Draw the overlays for one result (the caller holds the atomic update)."""
        with self._lock:
            self.placements = dict(placements)
            missed = unreached_m(assessment)
            for name, target in scenario.task.targets.items():
                if name not in self.lines:
                    if name not in missed:
                        continue
                    self.lines[name] = UnreachedLine(self.scene, name)
                line = self.lines[name]
                if name in missed:
                    hand = np.asarray(kin.frame(name).translation, dtype=float)
                    line.show(hand, np.asarray(target.position_m, dtype=float), missed[name])
                else:
                    line.hide()
            for effector, line in self.lines.items():
                if effector not in scenario.task.targets:
                    line.hide()
            self.holes.show(scenario, placements)
            self.reach.show(human, kin)

    def hide_missed(self) -> None:
        """Hide every missed-target line (a recorded motion poses the body, not the targets)."""
        with self._lock:
            for line in self.lines.values():
                line.hide()


__all__ = ["SceneOverlays", "UnreachedLine", "distance_text", "unreached_m"]
