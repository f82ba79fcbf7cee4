"""The right hand's reach envelope in the 3D scene: a translucent hull that moves with the trunk.

The hull (:func:`human_model.reach.reach_envelope`) is computed once per worker model, in the
frame of the trunk joint the arm hangs from; each result only moves that frame to the joint's
placement, ``p_world = R_base p + t_base``. Off until the View panel turns it on.
"""

from __future__ import annotations

import threading
from functools import lru_cache

import numpy as np
import viser

from human_model import HumanModel
from human_model.kinematics import KinematicSnapshot
from human_model.reach import ReachEnvelope, reach_envelope
from human_model.transforms import rotation_to_wxyz

from .viser_internals import set_node_pose

ENVELOPE_EFFECTOR = "right_hand"
ENVELOPE_RGB = (70, 140, 230)
ENVELOPE_OPACITY = 0.22


@lru_cache(maxsize=8)
def envelope_of(human: HumanModel) -> ReachEnvelope:
    """The right hand's envelope of a worker model (cached per model)."""
    return reach_envelope(human, ENVELOPE_EFFECTOR)


class ReachEnvelopeView:
    """The translucent reach hull of the current worker's right hand.

    Args:
        scene: The viser scene (shared by every browser).
    """

    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self._lock = threading.RLock()
        self._frame = scene.add_frame("/overlays/reach", show_axes=False, visible=False)
        self._mesh: viser.MeshHandle | None = None
        self._mesh_human: HumanModel | None = None
        self._human: HumanModel | None = None
        self._kin: KinematicSnapshot | None = None
        self.enabled = False
        """Whether the hull is drawn (tests read it)."""

    def set_enabled(self, enabled: bool) -> None:
        """Show or hide the hull now (drawn at the newest posture shown)."""
        with self._lock:
            self.enabled = enabled
            if enabled and self._human is not None and self._kin is not None:
                self._draw(self._human, self._kin)
            self._frame.visible = enabled and self._mesh is not None

    def show(self, human: HumanModel, kin: KinematicSnapshot) -> None:
        """Follow a new posture (computes nothing while off)."""
        with self._lock:
            self._human, self._kin = human, kin
            if self.enabled:
                self._draw(human, kin)

    def _draw(self, human: HumanModel, kin: KinematicSnapshot) -> None:
        envelope = envelope_of(human)
        if self._mesh is None or self._mesh_human is not human:  # a new worker: a new hull
            self._mesh = self.scene.add_mesh_simple(
                "/overlays/reach/hull",
                vertices=envelope.vertices_m.astype(np.float32),
                faces=envelope.faces.astype(np.uint32),
                color=ENVELOPE_RGB,
                opacity=ENVELOPE_OPACITY,
                flat_shading=False,
                cast_shadow=False,
                receive_shadow=False,
            )
            self._mesh_human = human
        base = kin.joint_placement(envelope.base_joint_id)
        set_node_pose(self._frame, base.translation, rotation_to_wxyz(base.rotation))
        if not self._frame.visible:
            self._frame.visible = True
