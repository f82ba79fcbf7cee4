import csv

import numpy as np
import pinocchio as pin
import pytest

from human_model import Anthropometry, HumanModel
from human_model._tables import DATA_DIR

REF_STATURE_MM = {"male": 1741.0, "female": 1735.0}
CASES = [(sex, p) for sex in ("male", "female") for p in (5.0, 50.0, 95.0)]


def deleva_rows(sex):
    with (DATA_DIR / "deleva_1996_segments.csv").open() as fh:
        return {r["segment"]: r for r in csv.DictReader(fh) if r["sex"] == sex}


@pytest.mark.parametrize(("sex", "percentile"), CASES)
def test_segment_masses_sum_to_body_mass(sex, percentile):
    anthro = Anthropometry.from_percentiles(sex, percentile)
    human = HumanModel.from_anthropometry(anthro)
    total = sum(i.mass for i in human.model.inertias)
    assert total == pytest.approx(anthro.mass_kg, rel=0.005)
    assert pin.computeTotalMass(human.model) == pytest.approx(total)


@pytest.mark.parametrize(("sex", "percentile"), CASES)
def test_segment_proportions_follow_de_leva(sex, percentile):
    anthro = Anthropometry.from_percentiles(sex, percentile)
    human = HumanModel.from_anthropometry(anthro)
    rows = deleva_rows(sex)
    by_kind = {}
    for seg in human.segments:
        by_kind.setdefault(seg.kind, []).append(seg)
    for kind, segs in by_kind.items():
        row = rows[kind]
        for seg in segs:
            ratio = float(row["length_mm"]) / REF_STATURE_MM[sex]
            assert seg.length_m == pytest.approx(ratio * anthro.stature_m, rel=1e-9), kind
            assert seg.mass_kg == pytest.approx(float(row["mass_pct"]) / 100 * anthro.mass_kg), kind
            # centre of mass at com_pct of the segment length from the origin landmark
            offset = seg.com_local - seg.origin_local
            expected = float(row["com_pct_from_origin"]) / 100 * seg.length_m
            along = float(offset @ seg.direction_local)
            assert along == pytest.approx(expected, rel=1e-9), kind


def test_stature_scales_lengths_and_mass_scales_masses():
    a = HumanModel.from_anthropometry(Anthropometry(sex="male", stature_m=1.6, mass_kg=70.0))
    b = HumanModel.from_anthropometry(Anthropometry(sex="male", stature_m=2.0, mass_kg=70.0))
    c = HumanModel.from_anthropometry(Anthropometry(sex="male", stature_m=1.6, mass_kg=105.0))
    for sa, sb, sc in zip(a.segments, b.segments, c.segments, strict=True):
        assert sb.length_m == pytest.approx(sa.length_m * 2.0 / 1.6)
        assert sb.mass_kg == pytest.approx(sa.mass_kg)
        assert sc.mass_kg == pytest.approx(sa.mass_kg * 1.5)
        assert sc.length_m == pytest.approx(sa.length_m)


def test_inertia_follows_radius_of_gyration(human):
    """I_long of the upper arm about its long axis is m (r_long L)^2 (de Leva)."""
    row = deleva_rows("male")["upper_arm"]
    seg = next(s for s in human.segments if s.name == "r_upper_arm")
    inertia = human.model.inertias[human.joint_id(seg.joint)]
    axis = seg.direction_local / np.linalg.norm(seg.direction_local)
    i_long = float(axis @ inertia.inertia @ axis)
    expected = seg.mass_kg * (float(row["r_longitudinal_pct"]) / 100 * seg.length_m) ** 2
    assert i_long == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("sex", ["male", "female"])
def test_vertex_is_at_stature_in_the_zero_posture(sex):
    human = HumanModel.from_anthropometry(Anthropometry(sex=sex, stature_m=1.8, mass_kg=80.0))
    q = np.zeros(human.model.nq)
    q[6] = 1.0
    q[2] = human.dimensions.lengths_m["hip_height"]
    data = human.create_data()
    pin.framesForwardKinematics(human.model, data, q)
    head = next(s for s in human.segments if s.kind == "head")
    top = data.oMf[human.frame_id(head.name)].translation[2]
    assert top == pytest.approx(1.8, abs=1e-9)
    sole = data.oMf[human.frame_id("right_foot")].translation[2]
    assert sole == pytest.approx(0.0, abs=1e-9)
