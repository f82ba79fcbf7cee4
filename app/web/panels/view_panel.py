"""View panel: camera presets per browser, and the reach envelope toggle.

Each preset frames the worker (who faces +x in the default scenarios): the middle between
the feet, at 55 % of the eye height. The front view looks back at the worker through the
fuselage skin, which its near clipping plane cuts away (a section view); the worker's eye
view looks along the gaze from the ``head`` effector (the eye point, x = gaze). Only the
browser whose button was clicked moves its camera.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import viser

from ..reach_view import ReachEnvelopeView

PRESETS = ("Front", "Side", "Top", "Worker's eyes")
"""The camera presets, in the panel's order."""
FRONT_DISTANCE_M = 2.6
SIDE_DISTANCE_M = 3.0
TOP_HEIGHT_M = 3.6
FRONT_CLEAR_M = 0.45
"""The front view's near plane lies this far in front of the worker's centre, metres (so the
skin 0.66 m ahead is clipped and the hands at 0.4 m are not)."""
DEFAULT_NEAR_M = 0.01
"""viser's default near plane, metres (restored by the other presets)."""
EYE_NEAR_M = 0.08
"""The eye view's near plane (clears the inside of the head), metres."""
GAZE_LOOK_M = 0.8
DEFAULT_CENTRE_M = (0.0, 0.0, 0.9)
DEFAULT_EYE_HEIGHT_M = 1.6


@dataclass(frozen=True)
class CameraPose:
    """Where a preset puts the camera."""

    position_m: tuple[float, float, float]
    look_at_m: tuple[float, float, float]
    up: tuple[float, float, float]
    near_m: float


def _vec(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def worker_centre_m(placements: Mapping[str, pin.SE3]) -> np.ndarray:
    """Between the feet, at 55 % of the eye height (a default before any result)."""
    if not {"right_foot", "left_foot", "head"} <= set(placements):
        return np.array(DEFAULT_CENTRE_M)
    feet = 0.5 * (placements["right_foot"].translation + placements["left_foot"].translation)
    eye_z = float(placements["head"].translation[2])
    return np.array([feet[0], feet[1], 0.55 * (eye_z if eye_z > 0.5 else DEFAULT_EYE_HEIGHT_M)])


def camera_preset(name: str, placements: Mapping[str, pin.SE3]) -> CameraPose:
    """The camera of preset ``name`` (one of :data:`PRESETS`) for the worker's placements.

    Raises:
        ValueError: An unknown preset name.
    """
    c = worker_centre_m(placements)
    up = (0.0, 0.0, 1.0)
    if name == "Front":
        position = c + np.array([FRONT_DISTANCE_M, 0.0, 0.25])
        return CameraPose(_vec(position), _vec(c), up, FRONT_DISTANCE_M - FRONT_CLEAR_M)
    if name == "Side":
        position = c + np.array([0.3, -SIDE_DISTANCE_M, 0.2])
        return CameraPose(_vec(position), _vec(c + [0.3, 0.0, 0.0]), up, DEFAULT_NEAR_M)
    if name == "Top":
        look = c + np.array([0.25, 0.0, -c[2]])
        position = look + np.array([-0.05, 0.0, TOP_HEIGHT_M])
        return CameraPose(_vec(position), _vec(look), up, DEFAULT_NEAR_M)
    if name == "Worker's eyes":
        head = placements.get("head")
        if head is None:
            eye = c + np.array([0.08, 0.0, DEFAULT_EYE_HEIGHT_M - c[2]])
            gaze = np.array([1.0, 0.0, 0.0])
        else:
            eye = np.asarray(head.translation, dtype=float)
            gaze = np.asarray(head.rotation, dtype=float)[:, 0]
        return CameraPose(_vec(eye), _vec(eye + GAZE_LOOK_M * gaze), up, EYE_NEAR_M)
    raise ValueError(f"unknown camera preset {name!r}; presets are {', '.join(PRESETS)}")


def apply_camera(camera: viser.CameraHandle, pose: CameraPose) -> None:
    """Move one browser's camera: position, then look-at (viser's position setter moves both)."""
    camera.near = pose.near_m
    camera.up_direction = pose.up
    camera.position = pose.position_m
    camera.look_at = pose.look_at_m


class ViewPanel:
    """Camera preset buttons (per browser) and the reach envelope checkbox (shared).

    Args:
        gui: The GUI to add to.
        placements: The effector placements of the newest result shown.
        reach: The scene's reach envelope.
    """

    def __init__(
        self,
        gui: viser.GuiApi,
        placements: Callable[[], Mapping[str, pin.SE3]],
        reach: ReachEnvelopeView,
    ) -> None:
        self._placements = placements
        self._reach = reach
        self.buttons: dict[str, viser.GuiButtonHandle] = {}
        for name in PRESETS:
            button = gui.add_button(name, hint=f"Camera: {name.lower()} view (this browser only)")
            button.on_click(self._preset_callback(name))
            self.buttons[name] = button
        gui.add_markdown("*Front* looks through the fuselage skin (cut away by the near plane).")
        self.envelope = gui.add_checkbox(
            "Reach envelope (right hand)",
            initial_value=False,
            hint="Where the right hand reaches with the trunk as it is (shoulder and elbow "
            "within their limits)",
        )
        self.envelope.on_update(self._envelope_changed)

    def _preset_callback(self, name: str) -> Callable[[viser.GuiEvent], None]:
        def callback(event: viser.GuiEvent) -> None:
            if event.client is None:
                return
            apply_camera(event.client.camera, camera_preset(name, self._placements()))

        return callback

    def _envelope_changed(self, _event: viser.GuiEvent) -> None:
        self._reach.set_enabled(bool(self.envelope.value))
