"""The numbers printed in Ma et al. 2010 (WINVR2010-3729), Tables 1 and 2, as typed data.

``None`` stands for the paper's "-" (Table 1) and ``math.inf`` for ">450" (Table 2).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

TABLE1_STRENGTH_LEVELS: tuple[str, ...] = ("S-2σ", "S-σ", "S", "S+σ", "S+2σ")
TABLE1_STRENGTH_Z: tuple[float, ...] = (-2.0, -1.0, 0.0, 1.0, 2.0)
TABLE1_M_LEVELS: tuple[str, ...] = ("m", "m+σm", "m+2σm")
TABLE1_M_Z: tuple[float, ...] = (0.0, 1.0, 2.0)
TABLE1_DURATION_S = 180.0

PAPER_TABLE1_PCT: tuple[tuple[float | None, ...], ...] = (
    (None, None, 69.9, 62.5, 56.3),
    (None, 63.2, 53.2, 46.4, 40.8),
    (64.9, 51.9, 43.0, 36.7, 31.9),
)
"""Strength reduction after 180 s (%), rows m levels, columns strength levels."""

HEIGHT_LEVELS: tuple[str, ...] = ("Low", "Average", "Tall")
WEIGHT_LEVELS: tuple[str, ...] = ("Light", "Average", "Heavy")
STRENGTH_LEVELS: tuple[str, ...] = ("Weak", "Average", "Strong")
M_LEVELS: tuple[str, ...] = ("Large", "Average", "Small")

_INF = math.inf
# rows: (height, weight) in the paper's order; columns: strength Weak/Average/Strong, then
# fatigue resistance Large/Average/Small
PAPER_TABLE2_S: dict[tuple[str, str], tuple[tuple[float, float, float], ...]] = {
    ("Low", "Light"): ((414, 328, 219), (_INF, _INF, _INF), (_INF, _INF, _INF)),
    ("Low", "Average"): ((408, 322, 241), (_INF, _INF, 416), (_INF, _INF, _INF)),
    ("Low", "Heavy"): ((401, 316, 144), (_INF, _INF, 412), (_INF, _INF, _INF)),
    ("Average", "Light"): ((409, 324, 216), (_INF, _INF, 417), (_INF, _INF, _INF)),
    ("Average", "Average"): ((403, 319, 147), (_INF, _INF, 414), (_INF, _INF, _INF)),
    ("Average", "Heavy"): ((399, 314, 139), (_INF, _INF, 410), (_INF, _INF, _INF)),
    ("Tall", "Light"): ((404, 320, 215), (_INF, _INF, 414), (_INF, _INF, _INF)),
    ("Tall", "Average"): ((400, 316, 219), (_INF, _INF, 411), (_INF, _INF, _INF)),
    ("Tall", "Heavy"): ((396, 313, 219), (_INF, _INF, 408), (_INF, _INF, _INF)),
}
"""Endurance (s) of the shoulder for 5 x (60 s work + 30 s rest); ``inf`` is the paper's ">450"."""

TABLE2_HORIZON_S = 450.0


def paper_table2_grid() -> list[list[list[list[float]]]]:
    """Table 2 as nested lists indexed [height][weight][strength][m]."""
    return [
        [[list(PAPER_TABLE2_S[(h, w)][s]) for s in range(3)] for w in WEIGHT_LEVELS]
        for h in HEIGHT_LEVELS
    ]


def table2_loss(endurance_grid_s: NDArray[np.float64]) -> float:
    """Mean absolute error (s) against Table 2 over all 81 cells.

    A numeric paper cell scores ``|min(e, 450) - paper|``; a ">450" paper cell scores
    ``max(0, 450 - e)`` (zero when the model also completes).
    """
    paper = np.array(paper_table2_grid(), dtype=np.float64)
    e = np.asarray(endurance_grid_s, dtype=np.float64)
    numeric = np.isfinite(paper)
    err_num = np.abs(np.minimum(e, TABLE2_HORIZON_S) - paper)[numeric]
    err_done = np.maximum(0.0, TABLE2_HORIZON_S - e)[~numeric]
    return float((err_num.sum() + err_done.sum()) / paper.size)
