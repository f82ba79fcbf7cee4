"""Every segment's display surface, in its body frame (metres), from the worker's body shape."""

from __future__ import annotations

import trimesh

from ..body_shape import BodyShape
from ..model import HumanModel
from .girths import LimbRadii
from .hand import fist_mesh
from .head import head_mesh
from .limbs import forearm_mesh, shank_mesh, thigh_mesh, upper_arm_mesh
from .shoe import shoe_mesh
from .trunk import trunk_meshes


def body_surface(human: HumanModel) -> dict[str, trimesh.Trimesh]:
    """Segment name to its closed display surface, in the segment's body frame.

    The body frame is the frame named after the segment, at its origin landmark, world-aligned in
    the zero posture. Shapes come from :class:`~human_model.body_shape.BodyShape` of the model's
    anthropometry; the skeleton (joint centres, segment lengths) from the model itself.
    """
    shape = BodyShape.from_anthropometry(human.anthropometry)
    lengths = human.dimensions.lengths_m
    radii = LimbRadii.from_shape(shape, lengths)
    out = dict(trunk_meshes(shape, lengths, radii))
    out["head_and_neck"] = head_mesh(shape, lengths, radii)
    hand_length = next(s.length_m for s in human.segments if s.kind == "hand")
    for side, palm_sign in (("r", 1.0), ("l", -1.0)):
        out[f"{side}_upper_arm"] = upper_arm_mesh(lengths, radii)
        out[f"{side}_forearm"] = forearm_mesh(lengths, radii)
        out[f"{side}_hand"] = fist_mesh(shape, hand_length, radii, palm_sign)
        out[f"{side}_thigh"] = thigh_mesh(shape, lengths, radii)
        out[f"{side}_shank"] = shank_mesh(lengths, radii)
        out[f"{side}_foot"] = shoe_mesh(shape, lengths)
    return {s.name: out[s.name] for s in human.segments}
