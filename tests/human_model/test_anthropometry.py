import csv
import math

import pytest
from pydantic import ValidationError
from scipy.stats import norm

from human_model import Anthropometry, InvalidAnthropometryError
from human_model._tables import DATA_DIR


def _ansur(variable, sex):
    with (DATA_DIR / "ansur2_population.csv").open() as fh:
        for row in csv.DictReader(fh):
            if row["variable"] == variable and row["sex"] == sex:
                return float(row["mean"]), float(row["sd"])
    raise AssertionError


@pytest.mark.parametrize(
    ("field", "value", "fragment"),
    [
        ("stature_m", 1.1, "1.2 to 2.3"),
        ("stature_m", 2.5, "1.2 to 2.3"),
        ("stature_m", math.nan, "stature_m"),
        ("mass_kg", 20.0, "30.0 to 200.0"),
        ("mass_kg", math.inf, "mass_kg"),
    ],
)
def test_out_of_range_values_are_rejected_with_the_allowed_range(field, value, fragment):
    kwargs = {"sex": "male", "stature_m": 1.75, "mass_kg": 75.0, field: value}
    with pytest.raises(ValidationError) as info:
        Anthropometry(**kwargs)
    text = str(info.value)
    assert field in text and fragment in text


def test_unknown_sex_and_unknown_fields_are_rejected():
    with pytest.raises(ValidationError, match="sex"):
        Anthropometry(sex="other", stature_m=1.7, mass_kg=70.0)
    with pytest.raises(ValidationError, match="extra"):
        Anthropometry(sex="male", stature_m=1.7, mass_kg=70.0, height=1.7)


@pytest.mark.parametrize("sex", ["male", "female"])
@pytest.mark.parametrize("percentile", [5.0, 50.0, 95.0])
def test_percentile_constructor_follows_the_ansur_normal_approximation(sex, percentile):
    a = Anthropometry.from_percentiles(sex, percentile)
    z = norm.ppf(percentile / 100)
    mean_h, sd_h = _ansur("stature", sex)
    mean_m, sd_m = _ansur("mass", sex)
    assert a.stature_m == pytest.approx(mean_h + z * sd_h)
    assert a.mass_kg == pytest.approx(mean_m + z * sd_m)


def test_percentiles_are_ordered_and_can_differ_between_stature_and_mass():
    p5, p50, p95 = (Anthropometry.from_percentiles("female", p) for p in (5, 50, 95))
    assert p5.stature_m < p50.stature_m < p95.stature_m
    tall_light = Anthropometry.from_percentiles("male", 95, mass_percentile=5)
    assert tall_light.stature_m > p95.stature_m - 0.2 and tall_light.mass_kg < p50.mass_kg


@pytest.mark.parametrize("bad", [0.0, 100.0, -3.0, math.nan])
def test_percentile_outside_range_raises_a_clear_error(bad):
    with pytest.raises(InvalidAnthropometryError, match="percentile must be from 0.1 to 99.9"):
        Anthropometry.from_percentiles("male", bad)
