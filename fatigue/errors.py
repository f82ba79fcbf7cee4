"""Typed exceptions raised by the fatigue package."""

from __future__ import annotations


class FatigueInputError(ValueError):
    """An input (schedule, parameter or option) is invalid.

    The message says what was wrong, where it was found and what is allowed.
    """


class UnknownParameterError(FatigueInputError, KeyError):
    """A parameter, joint or population requested from the data tables does not exist."""

    def __str__(self) -> str:
        """Return the plain message (KeyError would otherwise quote it)."""
        return str(self.args[0]) if self.args else ""
