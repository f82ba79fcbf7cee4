"""The handle a worker's hand grips: a cylinder in the hand effector frame.

The display fist (:mod:`human_model.surface.hand`) closes around this cylinder, and a tool model
puts its handle on it. In the effector frame (``right_hand`` / ``left_hand``, origin at the grip
centre at the 3rd metacarpal head, world-aligned in the zero posture, where the arm hangs with
the palm facing the body's midline and the thumb forward):

- centre: the frame origin;
- axis: ``+x``, along the knuckle row from the little finger to the index finger (up the
  handle of a pistol-grip drill held with the forearm forward and the thumb up);
- diameter: :data:`GRIP_DIAMETER_M`, a power-grip handle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import FrameNotFoundError

GRIP_DIAMETER_M = 0.035
"""Diameter of the gripped handle, metres."""
GRIP_EFFECTORS = ("right_hand", "left_hand")
"""Effectors that hold a handle."""


@dataclass(frozen=True)
class GripCylinder:
    """A gripped handle in its hand effector frame."""

    centre_m: np.ndarray
    """Centre of the handle (the effector frame origin), metres."""
    axis: np.ndarray
    """Unit axis along the knuckle row (little finger to index finger)."""
    diameter_m: float
    """Handle diameter, metres."""


def grip_axis_local(effector: str) -> np.ndarray:
    """Unit handle axis in the effector frame: ``+x`` for either hand.

    Raises:
        FrameNotFoundError: ``effector`` is not a hand.
    """
    if effector not in GRIP_EFFECTORS:
        raise FrameNotFoundError(effector, GRIP_EFFECTORS)
    return np.array([1.0, 0.0, 0.0])


def grip_cylinder(effector: str) -> GripCylinder:
    """The gripped handle of ``effector`` (centre, axis, diameter) in its effector frame.

    Raises:
        FrameNotFoundError: ``effector`` is not a hand.
    """
    return GripCylinder(np.zeros(3), grip_axis_local(effector), GRIP_DIAMETER_M)
