"""The worker's display surface: closed lofted meshes per segment, shaped by ANSUR II dimensions.

Display only: inertial properties stay de Leva's (:mod:`human_model.segments`).
"""

from .build import body_surface as body_surface
from .girths import LimbRadii as LimbRadii
from .sections import Section as Section
from .sections import fit_section as fit_section
from .sections import ramanujan_perimeter_m as ramanujan_perimeter_m

__all__ = ["LimbRadii", "Section", "body_surface", "fit_section", "ramanujan_perimeter_m"]
