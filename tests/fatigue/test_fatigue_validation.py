import math

import numpy as np
import pytest

from fatigue import FatigueInputError, MaFatigueModel, Schedule, ThreeCompartmentModel, render_cases
from fatigue.parameters import get_parameter
from fatigue.population import TruncatedNormal


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"duration_s": 0.0, "relative_load": 0.3}, "duration_s must be a finite number > 0"),
        ({"duration_s": -5.0, "relative_load": 0.3}, "duration_s must be a finite number > 0"),
        ({"duration_s": math.nan, "relative_load": 0.3}, "duration_s"),
        ({"duration_s": 10.0, "relative_load": 0.0}, "strictly between 0 and 1"),
        ({"duration_s": 10.0, "relative_load": 1.0}, "strictly between 0 and 1"),
        ({"duration_s": 10.0, "relative_load": -0.1}, "strictly between 0 and 1"),
        ({"duration_s": 10.0, "relative_load": math.nan}, "NaN"),
        ({"duration_s": 10.0, "relative_load": np.array([0.2, 1.2])}, "strictly between 0 and 1"),
        ({"duration_s": 10.0, "torque_Nm": -3.0}, "torque_Nm"),
    ],
)
def test_bad_segments_raise_clear_errors(kwargs, match):
    with pytest.raises(FatigueInputError, match=match):
        Schedule.continuous(**kwargs)


def test_work_segment_needs_exactly_one_load():
    with pytest.raises(FatigueInputError, match="exactly one of relative_load or torque_Nm"):
        Schedule.continuous(10.0)
    with pytest.raises(FatigueInputError, match="exactly one"):
        Schedule.continuous(10.0, 0.3, torque_Nm=5.0)


def test_error_from_plain_data_names_the_location():
    with pytest.raises(FatigueInputError, match=r"segments\.1"):
        Schedule.parse(
            {
                "segments": [
                    {"kind": "work", "duration_s": 5, "relative_load": 0.2},
                    {"kind": "rest", "duration_s": -1},
                ]
            }
        )
    with pytest.raises(FatigueInputError, match="at least one segment"):
        Schedule(segments=())


def test_bad_cycles_and_samples():
    with pytest.raises(FatigueInputError, match="n_cycles"):
        Schedule.cycles(0, work_s=60, rest_s=30, relative_load=0.3)
    with pytest.raises(FatigueInputError, match="RestSegment"):
        Schedule.cycles(2, work_s=60, rest_s=0, relative_load=0.3)
    with pytest.raises(FatigueInputError, match="strictly increasing"):
        Schedule.from_samples([0, 2, 1], [0.1, 0.1, 0.1])


@pytest.mark.parametrize("k", [0.0, -1.0, math.nan, np.array([1.0, 0.0])])
def test_bad_k(k):
    with pytest.raises(FatigueInputError, match="k_per_min"):
        MaFatigueModel(k_per_min=k)


@pytest.mark.parametrize("R", [-0.1, math.nan, math.inf])
def test_bad_R(R):
    with pytest.raises(FatigueInputError, match="R_per_min"):
        MaFatigueModel(k_per_min=1.0, R_per_min=R)


def test_R_zero_is_allowed():
    MaFatigueModel(k_per_min=1.0, R_per_min=0.0)


def test_bad_m_and_missing_strength():
    with pytest.raises(FatigueInputError, match="m_min"):
        MaFatigueModel.from_fatigue_resistance(0.0)
    with pytest.raises(FatigueInputError, match="strength_Nm"):
        MaFatigueModel(k_per_min=1.0).endurance_s(Schedule.continuous(10.0, torque_Nm=5.0))
    with pytest.raises(FatigueInputError, match="t_s"):
        MaFatigueModel(k_per_min=1.0).simulate(Schedule.continuous(10.0, 0.2), [-1.0])


def test_bad_3cc_parameters_and_unknown_joint():
    with pytest.raises(FatigueInputError, match="F_per_s"):
        ThreeCompartmentModel(F_per_s=0.0, R_per_s=0.001)
    with pytest.raises(FatigueInputError, match="available"):
        ThreeCompartmentModel.for_joint("wing")
    with pytest.raises(KeyError):
        get_parameter("ma", "shoulder", "nope")


def test_bad_distribution():
    with pytest.raises(FatigueInputError, match="sd"):
        TruncatedNormal(1.0, -1.0)


def test_render_cases_rejects_bad_options():
    with pytest.raises(FatigueInputError, match="table1, table2, all"):
        render_cases("table3")
    with pytest.raises(FatigueInputError, match="text, json"):
        render_cases("table1", "xml")
