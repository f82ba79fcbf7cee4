"""The built-in pistol drill, drawn in the right hand's effector frame (display only).

The effector frame ``right_hand`` (``assets/data/effectors.csv``) sits at the grip centre, the
3rd metacarpal head; in the neutral posture x points forward and z up, so the forearm runs
along +z from the hand and "distal" is -z. A fist holding a handle has the handle along its
knuckle row; with the arm hanging and the palm toward the thigh the knuckle row runs front
(index finger) to back (little finger), i.e. along the frame's x axis, index finger at +x.
Forward kinematics in the default drilling posture (``assets/scenarios/drilling.json``) puts
the frame's x axis 16 degrees from world up and its -z axis 14 degrees from world forward, as a
pistol drill is held: grip upright, barrel on top, bit forward.

So the parts, in that frame (metres):

- ``grip``: a cylinder :data:`DRILL_GRIP_DIAMETER_M` across along x, centred at the origin
  (the fist's handle), ``|x| <= DRILL_GRIP_LENGTH_M / 2``;
- ``battery``: the pack under the grip (below the little finger, -x);
- ``motor``: the motor housing, a cylinder along z whose axis runs
  :data:`DRILL_BIT_AXIS_OFFSET_M` toward +x (above the index finger), from over the wrist
  (+z) to the chuck;
- ``chuck``: a shorter, thinner cylinder in front of the motor;
- ``bit``: the drill bit, its tip at :func:`drill_tip_local_m`, ``(offset, 0, -0.30)``.

The tool's mass and centre of mass are the scenario's (``task.tool``); this mesh carries none.
"""

from __future__ import annotations

import numpy as np
import trimesh

from human_model.grip import GRIP_DIAMETER_M

DRILL_TIP_FROM_GRIP_M = 0.30
"""How far the bit tip reaches distally from the grip centre, along the bit (-z), metres."""
DRILL_GRIP_DIAMETER_M = GRIP_DIAMETER_M
"""Diameter of the handle cylinder the fist closes around, metres (the body surface's
:data:`human_model.grip.GRIP_DIAMETER_M`, so the fist and the handle are one size)."""
DRILL_GRIP_LENGTH_M = 0.12
"""Length of the handle cylinder along the knuckle row (x), metres."""
DRILL_BIT_AXIS_OFFSET_M = 0.08
"""The bit's axis runs this far toward the index finger (+x) from the grip centre, metres."""
MOTOR_RADIUS_M = 0.03
MOTOR_REAR_Z_M = 0.09
"""The motor housing reaches back over the wrist to this z, metres."""
MOTOR_FRONT_Z_M = -0.10
CHUCK_RADIUS_M = 0.018
CHUCK_FRONT_Z_M = -0.16
BIT_RADIUS_M = 0.004


def drill_tip_local_m() -> np.ndarray:
    """The bit tip in the hand's effector frame: ``(DRILL_BIT_AXIS_OFFSET_M, 0, -DRILL_TIP_FROM_GRIP_M)``."""
    return np.array([DRILL_BIT_AXIS_OFFSET_M, 0.0, -DRILL_TIP_FROM_GRIP_M])


def drill_tip_world_m(rotation: np.ndarray, translation_m: np.ndarray) -> np.ndarray:
    """The bit tip in the world for a hand placement: ``p_tip = R tip_local + t``."""
    return np.asarray(rotation, dtype=float) @ drill_tip_local_m() + np.asarray(translation_m)


def _cylinder_z(radius_m: float, z_low_m: float, z_high_m: float, x_m: float) -> trimesh.Trimesh:
    """A closed cylinder along z from ``z_low_m`` to ``z_high_m``, its axis at ``(x_m, 0)``."""
    part = trimesh.creation.cylinder(radius=radius_m, height=z_high_m - z_low_m, sections=24)
    part.apply_translation([x_m, 0.0, 0.5 * (z_low_m + z_high_m)])
    return part


def drill_parts() -> dict[str, trimesh.Trimesh]:
    """The drill's closed parts by name, in the hand's effector frame (see the module doc)."""
    grip = trimesh.creation.cylinder(
        radius=0.5 * DRILL_GRIP_DIAMETER_M, height=DRILL_GRIP_LENGTH_M, sections=24
    )
    grip.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0.0, 1.0, 0.0]))
    battery = trimesh.creation.box(extents=[0.035, 0.07, 0.09])
    battery.apply_translation([-0.5 * DRILL_GRIP_LENGTH_M - 0.0175, 0.0, 0.01])
    offset = DRILL_BIT_AXIS_OFFSET_M
    return {
        "grip": grip,
        "battery": battery,
        "motor": _cylinder_z(MOTOR_RADIUS_M, MOTOR_FRONT_Z_M, MOTOR_REAR_Z_M, offset),
        "chuck": _cylinder_z(CHUCK_RADIUS_M, CHUCK_FRONT_Z_M, MOTOR_FRONT_Z_M, offset),
        "bit": _cylinder_z(BIT_RADIUS_M, -DRILL_TIP_FROM_GRIP_M, CHUCK_FRONT_Z_M, offset),
    }


def drill_mesh() -> trimesh.Trimesh:
    """All of :func:`drill_parts` in one mesh (the scene draws the tool as one mesh)."""
    mesh = trimesh.util.concatenate(list(drill_parts().values()))
    assert isinstance(mesh, trimesh.Trimesh)
    return mesh


__all__ = [
    "DRILL_BIT_AXIS_OFFSET_M",
    "DRILL_GRIP_DIAMETER_M",
    "DRILL_GRIP_LENGTH_M",
    "DRILL_TIP_FROM_GRIP_M",
    "drill_mesh",
    "drill_parts",
    "drill_tip_local_m",
    "drill_tip_world_m",
]
