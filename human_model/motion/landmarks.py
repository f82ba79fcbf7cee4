"""Landmarks (joint centres) of the model and the BVH joint names that mark them.

A landmark is a point fixed on one body of the model: a DOF's joint centre, the wrist (the
hand segment's origin), the head effector (eyes) or the toe (middle of the front sole edge).
``LANDMARK_LINKS`` is the tree the retargeting walks, from the pelvis (mid-hip point) outward.

BVH names are matched case-insensitively after stripping a namespace prefix such as
``mixamorig:``. CMU-style files (the "cgspeed" BVH conversion, and the original ASF bone names)
and Mixamo-style files use the names in :data:`CMU_NAMES` and :data:`MIXAMO_NAMES`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..model import BASE_NQ, HumanModel
from .errors import SkeletonMappingError

REQUIRED_LANDMARKS = (
    "pelvis",
    "r_hip",
    "l_hip",
    "r_knee",
    "l_knee",
    "r_ankle",
    "l_ankle",
    "neck",
    "head",
    "r_shoulder",
    "l_shoulder",
    "r_elbow",
    "l_elbow",
    "r_wrist",
    "l_wrist",
)
"""Landmarks every BVH skeleton must provide (the pelvis as the mid-point of the hips)."""
OPTIONAL_LANDMARKS = ("r_toe", "l_toe")
"""Landmarks used when the skeleton has them (they fix the ankle angle)."""

LANDMARK_LINKS: tuple[tuple[str, str, str], ...] = (
    ("pelvis", "r_hip", "length"),
    ("pelvis", "l_hip", "length"),
    ("r_hip", "r_knee", "length"),
    ("l_hip", "l_knee", "length"),
    ("r_knee", "r_ankle", "length"),
    ("l_knee", "l_ankle", "length"),
    ("r_ankle", "r_toe", "length"),
    ("l_ankle", "l_toe", "length"),
    ("pelvis", "neck", "scaled"),
    ("neck", "head", "scaled"),
    ("neck", "r_shoulder", "rigid"),
    ("neck", "l_shoulder", "rigid"),
    ("r_shoulder", "r_elbow", "length"),
    ("l_shoulder", "l_elbow", "length"),
    ("r_elbow", "r_wrist", "length"),
    ("l_elbow", "l_wrist", "length"),
)
"""(parent, child, mode): ``length`` links are limb segments, so the target is the BVH
direction times our segment length; ``scaled`` links (pelvis-neck, which bends with the spine,
and neck-head) take the BVH vector times the rest-length ratio; ``rigid`` links (neck to both
shoulders, one rigid upper trunk) take our rest offsets turned by the BVH upper-trunk
rotation (a Kabsch fit of the neck-shoulder triangle to its rest pose)."""

_SIDES = {"r": "Right", "l": "Left"}


def _cmu() -> dict[str, tuple[str, ...]]:
    out: dict[str, tuple[str, ...]] = {"neck": ("Neck", "LowerNeck"), "head": ("Head",)}
    for s, side in _SIDES.items():
        out |= {
            f"{s}_hip": (f"{side}UpLeg", f"{s}femur"),
            f"{s}_knee": (f"{side}Leg", f"{s}tibia"),
            f"{s}_ankle": (f"{side}Foot", f"{s}foot"),
            f"{s}_toe": (f"{side}ToeBase", f"{s}toes"),
            f"{s}_shoulder": (f"{side}Arm", f"{s}humerus"),
            f"{s}_elbow": (f"{side}ForeArm", f"{s}radius"),
            f"{s}_wrist": (f"{side}Hand", f"{s}wrist"),
        }
    return out


def _mixamo() -> dict[str, tuple[str, ...]]:
    out: dict[str, tuple[str, ...]] = {"neck": ("Neck",), "head": ("Head",)}
    for s, side in _SIDES.items():
        out |= {
            f"{s}_hip": (f"{side}UpLeg",),
            f"{s}_knee": (f"{side}Leg",),
            f"{s}_ankle": (f"{side}Foot",),
            f"{s}_toe": (f"{side}ToeBase",),
            f"{s}_shoulder": (f"{side}Arm",),
            f"{s}_elbow": (f"{side}ForeArm",),
            f"{s}_wrist": (f"{side}Hand",),
        }
    return out


CMU_NAMES = _cmu()
"""Landmark to candidate BVH names (first present wins), CMU style."""
MIXAMO_NAMES = _mixamo()
"""Landmark to candidate BVH names, Mixamo style (after stripping ``mixamorig:``)."""


def strip_namespace(name: str) -> str:
    """``"mixamorig:LeftArm"`` -> ``"LeftArm"``: drop everything up to the last ``:``."""
    return name.rsplit(":", 1)[-1]


def map_bvh_names(names: tuple[str, ...]) -> tuple[str, dict[str, int]]:
    """(style, landmark -> joint index) for a BVH skeleton's joint names.

    The style is ``"mixamo"`` when any name carries the ``mixamorig`` prefix, else ``"cmu"``.
    The pelvis is not in the mapping (it is the mid-point of the hips).

    Raises:
        SkeletonMappingError: Required landmarks are missing; the message lists them and the
            names that were looked for.
    """
    style = "mixamo" if any(n.lower().startswith("mixamorig") for n in names) else "cmu"
    table = MIXAMO_NAMES if style == "mixamo" else CMU_NAMES
    index: dict[str, int] = {}
    for i, n in enumerate(names):
        index.setdefault(strip_namespace(n).lower(), i)
    found: dict[str, int] = {}
    missing = []
    for landmark in REQUIRED_LANDMARKS[1:] + OPTIONAL_LANDMARKS:
        hit = next((index[c.lower()] for c in table[landmark] if c.lower() in index), None)
        if hit is not None:
            found[landmark] = hit
        elif landmark in REQUIRED_LANDMARKS:
            missing.append(f"{landmark} (one of {', '.join(table[landmark])})")
    if missing:
        raise SkeletonMappingError(
            f"the {style}-style BVH skeleton lacks joints needed for retargeting: "
            f"{'; '.join(missing)}. Joints present: {', '.join(names)}"
        )
    return style, found


@dataclass(frozen=True)
class ModelLandmark:
    """A point fixed on one body of the model."""

    name: str
    """Landmark name, e.g. ``"r_knee"``."""
    joint_id: int
    """Pinocchio joint carrying the point."""
    local_m: np.ndarray
    """Point in that joint's frame, metres."""


def model_landmarks(human: HumanModel) -> dict[str, ModelLandmark]:
    """Every landmark of :data:`REQUIRED_LANDMARKS` and :data:`OPTIONAL_LANDMARKS` on ``human``."""
    model = human.model
    out: dict[str, ModelLandmark] = {
        "pelvis": ModelLandmark("pelvis", human.joint_id("pelvis"), np.zeros(3))
    }

    def at_joint(name: str, dof: str) -> None:
        out[name] = ModelLandmark(name, human.joint_id(dof), np.zeros(3))

    def at_frame(name: str, frame: str) -> None:
        f = model.frames[human.frame_id(frame)]
        out[name] = ModelLandmark(name, int(f.parentJoint), np.array(f.placement.translation))

    at_joint("neck", "neck_flexion")
    at_frame("head", "head")
    for s, side in (("r", "right"), ("l", "left")):
        at_joint(f"{s}_hip", f"{s}_hip_flexion")
        at_joint(f"{s}_knee", f"{s}_knee_flexion")
        at_joint(f"{s}_ankle", f"{s}_ankle_dorsiflexion")
        at_joint(f"{s}_shoulder", f"{s}_shoulder_flexion")
        at_joint(f"{s}_elbow", f"{s}_elbow_flexion")
        at_frame(f"{s}_wrist", f"{s}_hand")
        corners = human.foot_corners_local[f"{side}_foot"]
        out[f"{s}_toe"] = ModelLandmark(
            f"{s}_toe", human.joint_id(f"{s}_ankle_dorsiflexion"), corners[1:3].mean(axis=0)
        )
    return out


def landmark_positions(
    human: HumanModel, q: np.ndarray, names: tuple[str, ...], data: pin.Data | None = None
) -> np.ndarray:
    """World positions (len(names), 3) of landmarks in posture ``q``, metres."""
    marks = model_landmarks(human)
    data = data if data is not None else human.create_data()
    pin.forwardKinematics(human.model, data, human.check_q(q))
    return np.array([data.oMi[marks[n].joint_id].act(marks[n].local_m) for n in names])


def zero_posture(human: HumanModel) -> np.ndarray:
    """All angles zero, pelvis at the origin with the identity orientation."""
    q = np.zeros(human.model.nq)
    q[BASE_NQ - 1] = 1.0
    return q
