"""Typed exceptions of the motion package.

Every message says what was wrong, where (file, line or row, column or joint) and what is
allowed, so a user-facing layer can show it unchanged.
"""

from __future__ import annotations

from ..errors import HumanModelError


class MotionError(HumanModelError):
    """Base class of every error raised by :mod:`human_model.motion`."""


class InvalidTrajectoryError(MotionError):
    """A joint trajectory has the wrong shape, non-finite values or non-increasing time."""


class MotionFileError(MotionError):
    """A motion file (joint-angle CSV or BVH) is malformed; the message names file and place.

    Args:
        message: What was wrong and what is allowed.
        source: File name (or ``"<text>"``) the problem is in.
        line: 1-based line (BVH) or row (CSV) number, when known.
        column: Column name or 1-based column number, when known.
    """

    def __init__(
        self, message: str, source: str = "<text>", line: int | None = None, column: object = None
    ) -> None:
        self.source = source
        self.line = line
        self.column = column
        where = source
        if line is not None:
            where += f", line {line}"
        if column is not None:
            where += f", column {column}"
        super().__init__(f"{where}: {message}")


class JointLimitError(MotionFileError):
    """An angle lies outside its joint limits and the caller asked to refuse such files."""


class SkeletonMappingError(MotionError):
    """A BVH skeleton lacks joints needed to map it onto the model (the message lists them)."""
