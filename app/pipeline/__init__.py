"""The assessment pipeline: scenario in, assessment out (pure, no viser)."""

from .assessment import AssessOptions as AssessOptions
from .assessment import assess as assess
from .results import Assessment as Assessment

__all__ = ["AssessOptions", "Assessment", "assess"]
