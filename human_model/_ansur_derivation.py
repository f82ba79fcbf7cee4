"""Derive ``assets/data/ansur2_body_dimensions.csv`` from the ANSUR II public working databases.

Not used at run time: the shipped table is the product. To rebuild it, get the two public CSV
files (``ANSUR II MALE Public.csv``, 4,082 men, and ``ANSUR II FEMALE Public.csv``, 1,986
women; OPEN Design Lab release, mirrored at ``github.com/senihberkay/US-Army-ANSUR-II``) and run::

    python -m human_model._ansur_derivation "ANSUR II MALE Public.csv" "ANSUR II FEMALE Public.csv"

Units in the public files: every length in millimetres, ``weightkg`` in units of 0.1 kg
(815 = 81.5 kg). The table holds metres and kilograms.

Per sex and dimension ``y`` (metres) it writes the unweighted sample mean and SD (``n - 1``),
and the ordinary least-squares fit on stature ``H`` (m) and body mass ``M`` (kg)::

    y = b0 + b_H * H + b_M * M + e,      e ~ N(0, residual_sd**2)

with ``residual_sd = sqrt(sum(e**2) / (n - 3))`` and ``R^2 = 1 - sum(e**2) / sum((y - ybar)**2)``.
An OLS fit with an intercept passes through the sample means, so ``b0 + b_H * Hbar + b_M * Mbar``
equals ``ybar`` (the shipped table's round-off aside).
"""

from __future__ import annotations

import csv
import io
import sys
from pathlib import Path

import numpy as np

from ._tables import DATA_DIR
from .body_dimension_table import BODY_DIMENSION_TABLE, COLUMNS

TABLE = BODY_DIMENSION_TABLE
HEADER = list(COLUMNS)

DIMENSIONS: tuple[tuple[str, str, str], ...] = (
    ("chest_circumference", "chestcircumference", "chest girth at the nipples, under the arms"),
    ("chest_breadth", "chestbreadth", "chest breadth at the nipples"),
    ("chest_depth", "chestdepth", "chest depth at the nipples"),
    ("chest_height", "chestheight", "height of the chest (nipple) level above the floor"),
    ("waist_circumference", "waistcircumference", "waist girth at the omphalion"),
    ("waist_breadth", "waistbreadth", "waist breadth at the omphalion"),
    ("waist_depth", "waistdepth", "waist depth at the omphalion"),
    ("waist_height", "waistheightomphalion", "height of the omphalion above the floor"),
    ("hip_circumference", "buttockcircumference", "hip girth at the buttocks' greatest protrusion"),
    ("hip_breadth", "hipbreadth", "hip breadth at the buttocks, standing"),
    ("buttock_depth", "buttockdepth", "hip depth at the buttocks"),
    ("buttock_height", "buttockheight", "height of the buttocks' greatest protrusion"),
    ("crotch_height", "crotchheight", "height of the crotch above the floor"),
    ("thigh_circumference", "thighcircumference", "thigh girth at the gluteal furrow"),
    ("lower_thigh_circumference", "lowerthighcircumference", "thigh girth just above the knee"),
    ("calf_circumference", "calfcircumference", "greatest calf girth"),
    ("ankle_circumference", "anklecircumference", "least girth above the malleoli"),
    ("upper_arm_circumference", "bicepscircumferenceflexed", "biceps girth, flexed"),
    ("forearm_circumference", "forearmcircumferenceflexed", "greatest forearm girth, flexed"),
    ("wrist_circumference", "wristcircumference", "wrist girth at the styloid processes"),
    ("neck_circumference", "neckcircumference", "neck girth below the larynx"),
    ("biacromial_breadth", "biacromialbreadth", "distance between the acromion tips"),
    ("bideltoid_breadth", "bideltoidbreadth", "breadth across the deltoids"),
    ("head_length", "headlength", "glabella to the back of the head"),
    ("head_breadth", "headbreadth", "greatest head breadth above the ears"),
    ("menton_sellion_length", "mentonsellionlength", "chin (menton) to the nasal root (sellion)"),
    ("hand_length", "handlength", "wrist crease to the tip of the middle finger"),
    ("hand_breadth", "handbreadth", "breadth across the metacarpal heads"),
    ("foot_length", "footlength", "heel to the tip of the longest toe"),
    ("foot_breadth", "footbreadthhorizontal", "greatest foot breadth"),
    ("heel_breadth", "heelbreadth", "heel breadth"),
)
"""(table name, ANSUR II variable, what it is)."""

SOURCE = (
    "computed by human_model/_ansur_derivation.py from the ANSUR II public working databases "
    "({n} {who}; OPEN Design Lab release via github.com/senihberkay/US-Army-ANSUR-II @da756f4), "
    "unweighted OLS on stature and mass"
)


def read_ansur(raw: bytes) -> dict[str, np.ndarray]:
    """Columns of one public ANSUR II CSV as float arrays (lengths in mm, ``weightkg`` in 0.1 kg).

    The male file is Latin-1, the female one UTF-8 with a byte-order mark; both are read.
    """
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    rows = list(csv.DictReader(io.StringIO(text)))
    wanted = {"stature", "weightkg"} | {var for _, var, _ in DIMENSIONS}
    return {k: np.array([float(r[k]) for r in rows]) for k in wanted}


def fit_rows(columns: dict[str, np.ndarray], sex: str) -> list[dict[str, str]]:
    """The table rows of one sex: mean, SD and the OLS fit on stature (m) and mass (kg)."""
    stature_m = columns["stature"] / 1000.0
    mass_kg = columns["weightkg"] / 10.0
    design = np.column_stack([np.ones_like(stature_m), stature_m, mass_kg])
    n = stature_m.size
    who = "men" if sex == "male" else "women"
    out = []
    for name, var, description in DIMENSIONS:
        y = columns[var] / 1000.0
        coef, *_ = np.linalg.lstsq(design, y, rcond=None)
        resid = y - design @ coef
        ss_res = float(resid @ resid)
        ss_tot = float(((y - y.mean()) ** 2).sum())
        out.append(
            {
                "dimension": name,
                "sex": sex,
                "ansur_variable": var,
                "n": str(n),
                "mean_m": f"{y.mean():.6f}",
                "sd_m": f"{y.std(ddof=1):.6f}",
                "intercept_m": f"{coef[0]:.7f}",
                "per_stature_m_per_m": f"{coef[1]:.7f}",
                "per_mass_m_per_kg": f"{coef[2]:.8f}",
                "residual_sd_m": f"{np.sqrt(ss_res / (n - 3)):.6f}",
                "r_squared": f"{1.0 - ss_res / ss_tot:.4f}",
                "description": description,
                "source": SOURCE.format(n=f"{n:,}", who=who),
                "confidence": "C",
            }
        )
    return out


def main(argv: list[str]) -> None:
    """Write the table from the male and the female public CSV (paths in ``argv``)."""
    male, female = (Path(p).read_bytes() for p in argv)
    rows = fit_rows(read_ansur(male), "male") + fit_rows(read_ansur(female), "female")
    with (DATA_DIR / TABLE).open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=HEADER, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)


if __name__ == "__main__":
    main(sys.argv[1:])
