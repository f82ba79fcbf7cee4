"""The ANSUR II body-dimension table, its loader, the fitted body shape and the section fits."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from human_model import Anthropometry
from human_model._ansur_derivation import DIMENSIONS, fit_rows
from human_model._tables import read_table
from human_model.body_dimension_table import (
    BODY_DIMENSION_TABLE,
    BodyDimensionTableError,
    body_dimension_regressions,
    parse_rows,
)
from human_model.body_shape import BodyShape, dimension_names
from human_model.surface.sections import (
    fit_section,
    ramanujan_perimeter_m,
    superellipse_perimeter_m,
    superellipse_ring,
)

DATA = Path(__file__).resolve().parents[2] / "assets" / "data"


def _csv(name):
    with (DATA / name).open(newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _population_mean(variable, sex):
    row = next(
        r for r in _csv("ansur2_population.csv") if r["variable"] == variable and r["sex"] == sex
    )
    return float(row["mean"])


def test_every_row_has_a_source_and_a_confidence_and_both_sexes_have_every_dimension():
    rows = _csv(BODY_DIMENSION_TABLE)
    assert all(r["source"].strip() and r["confidence"] in {"P", "S", "C", "D", "U"} for r in rows)
    for sex in ("male", "female"):
        assert {r["dimension"] for r in rows if r["sex"] == sex} == set(dimension_names())


def test_the_regressions_give_the_table_means_at_the_mean_stature_and_mass():
    # an OLS fit with an intercept passes through the sample means; ansur2_population.csv rounds
    # stature to 0.1 mm and mass to 0.1 kg, so allow what that round-off can move
    for row in _csv(BODY_DIMENSION_TABLE):
        h, m = _population_mean("stature", row["sex"]), _population_mean("mass", row["sex"])
        b0, bh, bm = (
            float(row[k]) for k in ("intercept_m", "per_stature_m_per_m", "per_mass_m_per_kg")
        )
        tol = abs(bh) * 5e-5 + abs(bm) * 0.05 + 2e-6
        assert b0 + bh * h + bm * m == pytest.approx(float(row["mean_m"]), abs=tol), row[
            "dimension"
        ]


def test_the_fit_explains_what_it_claims_and_the_girths_grow_with_mass():
    for reg in body_dimension_regressions().values():
        assert reg.residual_sd_m <= reg.sd_m * math.sqrt(1.0 - reg.r_squared) * 1.01 + 1e-6
        if reg.dimension.endswith("circumference"):
            assert reg.per_mass_m_per_kg > 0.0


def _ratio_from_csv(dimension, a, b):
    rows = {(r["sex"], r["dimension"]): r for r in _csv(BODY_DIMENSION_TABLE)}

    def value(anth):
        r = rows[(anth.sex, dimension)]
        return (
            float(r["intercept_m"])
            + float(r["per_stature_m_per_m"]) * anth.stature_m
            + float(r["per_mass_m_per_kg"]) * anth.mass_kg
        )

    return value(b) / value(a)


@pytest.mark.parametrize("dimension", ["chest_breadth", "hip_breadth", "thigh_circumference"])
def test_a_5th_percentile_woman_and_a_95th_percentile_man_differ_as_the_table_predicts(dimension):
    woman = Anthropometry.from_percentiles("female", 5.0)
    man = Anthropometry.from_percentiles("male", 95.0)
    shape_w, shape_m = BodyShape.from_anthropometry(woman), BodyShape.from_anthropometry(man)
    ratio = getattr(shape_m, f"{dimension}_m") / getattr(shape_w, f"{dimension}_m")
    assert ratio == pytest.approx(_ratio_from_csv(dimension, woman, man), rel=1e-12)
    assert ratio > 1.1  # the man is clearly broader


def test_the_guard_band_keeps_impossible_bodies_positive_and_leaves_the_sample_alone():
    thin = BodyShape.from_anthropometry(Anthropometry(sex="female", stature_m=2.3, mass_kg=30.0))
    assert all(getattr(thin, f"{n}_m") > 0.0 for n in dimension_names())
    # the raw fit of this worker's waist depth is negative; the band holds it at 0.55 x mean x H/Hbar
    reg = body_dimension_regressions()[("female", "waist_depth")]
    assert reg.predict_m(2.3, 30.0) < 0.0
    hbar = _population_mean("stature", "female")
    assert thin.waist_depth_m == pytest.approx(0.55 * reg.mean_m * 2.3 / hbar)
    mean = BodyShape.from_anthropometry(Anthropometry(sex="male", stature_m=1.7562, mass_kg=85.5))
    assert mean.chest_circumference_m == pytest.approx(
        body_dimension_regressions()[("male", "chest_circumference")].mean_m, abs=1e-3
    )


def test_a_bad_row_names_its_line_and_column_and_nothing_is_cached():
    rows = [dict(r) for r in read_table(BODY_DIMENSION_TABLE)]
    good = parse_rows(tuple(rows))
    rows[3]["per_mass_m_per_kg"] = "abc"
    with pytest.raises(BodyDimensionTableError, match=r"line 5 .*per_mass_m_per_kg.*'abc'"):
        parse_rows(tuple(rows))
    rows[3] = dict(read_table(BODY_DIMENSION_TABLE)[3], sex="other")
    with pytest.raises(BodyDimensionTableError, match="line 5.*sex must be"):
        parse_rows(tuple(rows))
    rows[3] = dict(read_table(BODY_DIMENSION_TABLE)[3], r_squared="1.5")
    with pytest.raises(BodyDimensionTableError, match="r_squared must be from 0 to 1"):
        parse_rows(tuple(rows))
    rows[3] = dict(read_table(BODY_DIMENSION_TABLE)[4])
    with pytest.raises(BodyDimensionTableError, match="appears twice"):
        parse_rows(tuple(rows))
    assert body_dimension_regressions() == good


def test_the_derivation_recovers_known_coefficients_from_millimetre_and_decigram_columns():
    rng = np.random.default_rng(3)
    stature_mm = rng.normal(1750.0, 70.0, 500)
    weight_01kg = rng.normal(850.0, 140.0, 500)
    cols = {"stature": stature_mm, "weightkg": weight_01kg}

    for i, (_, var, _) in enumerate(DIMENSIONS):
        # y (mm) = 100 + 0.1 i * H (mm) + 2 * M (kg)
        cols[var] = 100.0 + 0.1 * i * stature_mm + 2.0 * weight_01kg / 10.0
    rows = fit_rows(cols, "male")
    for i, row in enumerate(rows):
        assert float(row["intercept_m"]) == pytest.approx(0.1, abs=1e-6)
        assert float(row["per_stature_m_per_m"]) == pytest.approx(0.1 * i, abs=1e-6)
        assert float(row["per_mass_m_per_kg"]) == pytest.approx(0.002, abs=1e-7)
        assert float(row["residual_sd_m"]) < 1e-6


def test_ramanujan_matches_a_fine_polygon_and_fit_section_matches_the_girth():
    for a, b in [(0.1, 0.1), (0.16, 0.11), (0.2, 0.05)]:
        ring = superellipse_ring(a, b, 2.0, 20000)
        poly = np.linalg.norm(np.diff(ring, axis=0, append=ring[:1]), axis=1).sum()
        assert ramanujan_perimeter_m(a, b) == pytest.approx(poly, rel=1e-6)
    assert ramanujan_perimeter_m(0.1, 0.1) == pytest.approx(2 * math.pi * 0.1, rel=1e-12)
    # inside the exponent range: breadth, depth and girth all kept
    sec = fit_section(0.0, 0.33, 0.24, 0.95)
    assert 2 * sec.half_width_m == pytest.approx(0.33) and 2 * sec.half_depth_m == pytest.approx(
        0.24
    )
    assert 2.0 < sec.exponent < 3.0
    # too long for the roundest box of that depth: the depth grows, the breadth stays
    wide = fit_section(0.0, 0.29, 0.25, 1.06)
    assert 2 * wide.half_width_m == pytest.approx(0.29) and wide.half_depth_m > 0.125
    for s in (sec, wide, fit_section(0.0, 0.3, 0.3, 0.8)):
        girth = {0.33: 0.95, 0.29: 1.06, 0.3: 0.8}[round(2 * s.half_width_m, 2)]
        assert superellipse_perimeter_m(
            s.half_width_m, s.half_depth_m, s.exponent
        ) == pytest.approx(girth, rel=1e-4)
