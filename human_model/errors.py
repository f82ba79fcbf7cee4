"""Typed exceptions of the human model.

Every error says what was wrong, where, and what is allowed, so that a user-facing layer can
show the message unchanged.
"""

from __future__ import annotations


class HumanModelError(ValueError):
    """Base class of every error raised by :mod:`human_model`."""


class InvalidAnthropometryError(HumanModelError):
    """An anthropometric input (sex, stature, mass, percentile) is out of its allowed range."""


class DataTableError(HumanModelError):
    """A shipped data table (CSV under ``assets/data``) is missing, malformed or inconsistent."""


class FrameNotFoundError(HumanModelError):
    """An effector or frame name is not part of the model.

    Args:
        name: The name that was asked for.
        valid_names: The names that exist.
    """

    def __init__(self, name: str, valid_names: list[str] | tuple[str, ...]) -> None:
        self.name = name
        self.valid_names = tuple(valid_names)
        super().__init__(
            f"unknown effector or frame {name!r}; valid names are: {', '.join(self.valid_names)}"
        )


class InvalidTargetError(HumanModelError):
    """An IK target is malformed: not finite, wrong shape, or names an unknown effector."""


class InvalidPostureError(HumanModelError):
    """A configuration vector has the wrong size, is not finite, or has a non-unit quaternion."""


class InvalidLoadError(HumanModelError):
    """A hand load (mass, force, moment, centre of mass) is not finite or out of range."""
