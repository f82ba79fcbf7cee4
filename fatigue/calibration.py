"""How the case-study assumptions were derived from Ma et al. 2010's own tables.

* Table 1: ``-ln(1 - x) m / T = f_S / (1 + z CV)`` for a cell with reduction ``x`` at strength
  level ``z``, so ``1/f`` is *linear* in ``z``: ``1/f = 1/f_S + (CV/f_S) z``. A straight-line
  least-squares fit over the 12 numeric cells gives ``f_S`` and ``CV``.
* Table 2: the recovery rate ``R`` and a linear load model ``f_HW = f0 (1 + a_H z_H/2 +
  a_W z_W/2)`` are fitted by minimising the mean absolute endurance error over all 81 cells
  (:func:`table2_loss`), with ``m`` at mean ± 1 SD and strength at mean ± 2 SD (CV from Table 1).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize

from .cases import case2_subgroups
from .paper_tables import PAPER_TABLE1_PCT, TABLE1_DURATION_S, TABLE1_STRENGTH_Z, table2_loss
from .subgroups import LinearLoadModel

FloatArray = NDArray[np.float64]


class Table1Derivation(NamedTuple):
    """Relative load at mean strength and strength CV implied by Table 1."""

    relative_load_at_mean: float
    strength_cv: float


def derive_table1_load_and_cv(m_levels_min: tuple[float, ...]) -> Table1Derivation:
    """Fit ``1/f = 1/f_S + (CV/f_S) z`` to Table 1's numeric cells (see module docstring)."""
    z, inv_f = [], []
    minutes = TABLE1_DURATION_S / 60.0
    for m, row in zip(m_levels_min, PAPER_TABLE1_PCT, strict=True):
        for zz, pct in zip(TABLE1_STRENGTH_Z, row, strict=True):
            if pct is not None:
                f = -math.log(1.0 - pct / 100.0) * m / minutes
                z.append(zz)
                inv_f.append(1.0 / f)
    slope, intercept = np.polyfit(np.array(z), np.array(inv_f), 1)
    return Table1Derivation(1.0 / intercept, slope / intercept)


class Table2Fit(NamedTuple):
    """Fitted load model for Table 2 at a given R."""

    R_per_min: float
    f0: float
    per_2sd_height: float
    per_2sd_weight: float
    loss_s: float


def table2_model_loss(
    R_per_min: float, f0: float, per_2sd_height: float, per_2sd_weight: float
) -> float:
    """:func:`table2_loss` of the Ma model with the given R and linear load model."""
    if R_per_min < 0 or f0 <= 0:
        return math.inf
    table = case2_subgroups(
        LinearLoadModel(f0, per_2sd_height, per_2sd_weight), R_per_min=R_per_min
    )
    return table2_loss(table.endurance_grid())


def fit_table2_load_model(
    R_per_min: float, start: tuple[float, float, float] = (0.15, 0.01, 0.01)
) -> Table2Fit:
    """Fit (f0, a_H, a_W) for a fixed R by Nelder-Mead on :func:`table2_model_loss`."""
    res = minimize(
        lambda x: table2_model_loss(R_per_min, float(x[0]), float(x[1]), float(x[2])),
        np.array(start),
        method="Nelder-Mead",
        options={"xatol": 1e-6, "fatol": 1e-6, "maxiter": 2000},
    )
    return Table2Fit(R_per_min, float(res.x[0]), float(res.x[1]), float(res.x[2]), float(res.fun))


def recovery_rate_profile(R_values_per_min: tuple[float, ...]) -> tuple[Table2Fit, ...]:
    """Best Table 2 loss for each R (load model refitted at each R)."""
    return tuple(fit_table2_load_model(R) for R in R_values_per_min)
