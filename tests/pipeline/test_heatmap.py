import math
import threading
from pathlib import Path

import numpy as np
import pytest

from app.pipeline import AssessOptions, assess
from app.pipeline.heatmap import (
    ENDURANCE_BANDS,
    MAX_POINTS,
    PERCENT_CAPABLE_BANDS,
    UNREACHED_RGB,
    HeatmapSpec,
    HeatmapSpecError,
    heatmap,
    heatmap_colors,
    heatmap_legend,
)
from app.pipeline.sweep import sweep_metrics
from app.scenario import load_scenario
from app.scenario.schema import PostureSpec, TargetSpec

SCENARIOS = Path(__file__).resolve().parents[2] / "assets" / "scenarios"
LIVE = AssessOptions(population=False)
HAND = (0.38, -0.2, 1.25)


@pytest.fixture(scope="module")
def drilling():
    return load_scenario(SCENARIOS / "drilling.json").scenario


def _with_target(scenario, effector, position):
    targets = {**scenario.task.targets}
    old = targets.get(effector)
    p = tuple(float(c) for c in position)
    targets[effector] = (
        old.model_copy(update={"position_m": p}) if old else TargetSpec(position_m=p)
    )
    task = scenario.task.model_copy(update={"targets": targets})
    return scenario.model_copy(update={"task": task, "posture": None})


@pytest.mark.parametrize(
    ("plane", "u", "v", "w"), [("frontal", 1, 2, 0), ("sagittal", 0, 2, 1), ("horizontal", 0, 1, 2)]
)
def test_the_grid_spans_the_plane_around_its_centre(plane, u, v, w):
    spec = HeatmapSpec(plane, (0.4, -0.1, 1.2), width_m=0.6, height_m=0.4, n_u=4, n_v=3)
    p = spec.points_m()
    assert p.shape == (12, 3) and spec.shape == (1, 3, 4)
    assert np.all(p[:, w] == spec.centre_m[w])  # all in the plane through the centre
    assert p[:, u].max() - p[:, u].min() == pytest.approx(0.6)
    assert p[:, v].max() - p[:, v].min() == pytest.approx(0.4)
    assert p.mean(axis=0) == pytest.approx(spec.centre_m)
    # grid order: u runs fastest, then v
    assert p[1, u] - p[0, u] == pytest.approx(0.2) and p[1, v] == p[0, v]
    assert p[4, v] - p[0, v] == pytest.approx(0.2) and p[4, u] == p[0, u]
    assert spec.spacing_m == pytest.approx(0.2)


def test_a_volume_stacks_planes_along_the_normal_and_one_point_sits_at_the_centre():
    box = HeatmapSpec("frontal", HAND, 0.4, 0.4, n_u=3, n_v=3, depth_m=0.3, n_w=4)
    p = box.points_m().reshape(4, 9, 3)
    assert box.n_points == 36
    assert np.allclose(np.diff(p[:, 0, 0]), 0.1)  # layers 0.1 m apart along x
    assert np.all(p[:, :, 0] == p[:, :1, 0])  # each layer is one frontal plane
    single = HeatmapSpec("sagittal", HAND, 0.0, 0.0, n_u=1, n_v=1)
    assert single.points_m().tolist() == [list(HAND)]
    assert single.spacing_m == math.inf


def test_each_point_is_what_assess_gives_for_that_target(drilling):
    # Same posture call from the same (neutral) start as assess(), same torques and strengths,
    # the same closed-form Ma model: only the vectorised evaluation of the last step differs,
    # so the numbers agree to floating-point rounding (1e-9 relative is a loose bound).
    spec = HeatmapSpec("sagittal", HAND, width_m=0.5, height_m=0.6, n_u=3, n_v=3)
    hm = heatmap(drilling, spec)
    assert hm.n == 9 and not hm.cancelled
    assert np.array_equal(hm.points_m, spec.points_m())
    for k in (0, 4, 8, 5):
        m = sweep_metrics(assess(_with_target(drilling, "right_hand", hm.points_m[k]), LIVE))
        assert hm.endurance_s[k] == pytest.approx(m.endurance_s, rel=1e-9)
        assert hm.peak_relative_load[k] == pytest.approx(m.peak_relative_load, rel=1e-9)
        assert hm.percent_capable[k] == pytest.approx(m.percent_capable, abs=1e-9)
        assert bool(hm.reached[k]) == m.reached
        assert hm.critical_dof[k] == m.critical_dof
    # closer to the body and lower loads the shoulder less than far forward and high
    near_low, far_high = 0, 8
    assert hm.peak_relative_load[far_high] > hm.peak_relative_load[near_low]


def test_in_predict_mode_each_point_is_the_predicted_posture_assess_gives(drilling):
    predict = drilling.model_copy(
        update={"task": drilling.task.model_copy(update={"posture_mode": "predict"})}
    )
    spec = HeatmapSpec("frontal", HAND, width_m=0.3, height_m=0.0, n_u=2, n_v=1)
    hm = heatmap(predict, spec)
    dls = heatmap(drilling, spec)
    for k in range(2):
        m = sweep_metrics(assess(_with_target(predict, "right_hand", hm.points_m[k]), LIVE))
        assert hm.peak_relative_load[k] == pytest.approx(m.peak_relative_load, rel=1e-9)
        assert hm.endurance_s[k] == pytest.approx(m.endurance_s, rel=1e-9)
        # the least-effort posture never loads its worst joint more than DLS does here
        assert hm.peak_relative_load[k] <= dls.peak_relative_load[k] + 1e-9


def test_a_hand_without_a_target_gets_one_and_matches_assess(drilling):
    spec = HeatmapSpec("frontal", (0.35, 0.25, 1.1), 0.0, 0.0, n_u=1, n_v=1, effector="left_hand")
    hm = heatmap(drilling, spec)
    m = sweep_metrics(assess(_with_target(drilling, "left_hand", spec.centre_m), LIVE))
    assert hm.peak_relative_load[0] == pytest.approx(m.peak_relative_load, rel=1e-9)
    assert hm.endurance_s[0] == pytest.approx(m.endurance_s, rel=1e-9)


def test_targets_out_of_reach_are_flagged_and_grey(drilling):
    line = HeatmapSpec("horizontal", (1.2, -0.2, 1.25), width_m=1.8, height_m=0.0, n_u=4, n_v=1)
    hm = heatmap(drilling, line)  # x = 0.3, 0.9, 1.5 and 2.1 m in front of the worker
    reached = hm.reached.tolist()
    assert reached[0] and not reached[-1]
    assert reached == sorted(reached, reverse=True)  # once out of reach, further is too
    colours = heatmap_colors(hm.endurance_s, "endurance_s", hm.reached)
    for ok, colour in zip(reached, colours):
        assert (tuple(colour) == UNREACHED_RGB) == (not ok)


def test_progress_after_each_point_and_cancel_returns_the_points_so_far(drilling):
    spec = HeatmapSpec("frontal", HAND, 0.4, 0.4, n_u=3, n_v=3)
    calls = []
    cancel = threading.Event()

    def progress(done, total):
        calls.append((done, total))
        if done == 3:
            cancel.set()

    hm = heatmap(drilling, spec, progress=progress, cancel=cancel)
    assert calls == [(1, 9), (2, 9), (3, 9)]
    assert hm.cancelled and hm.n == 3
    assert hm.grid_index.tolist() == [0, 1, 2]
    assert np.array_equal(hm.points_m, spec.points_m()[:3])
    assert hm.endurance_s.shape == hm.reached.shape == (3,)
    done = threading.Event()
    done.set()
    empty = heatmap(drilling, spec, cancel=done)
    assert empty.cancelled and empty.n == 0 and empty.endurance_s.shape == (0,)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"plane": "coronal"}, "plane 'coronal' is not one of frontal, sagittal, horizontal"),
        ({"effector": "head"}, "effector 'head' is not one of right_hand, left_hand"),
        ({"centre_m": (0.0, math.nan, 1.0)}, "centre_m must be 3 finite numbers"),
        ({"centre_m": (0.0, 1.0)}, "centre_m must be 3 finite numbers"),
        ({"centre_m": "here"}, "centre_m must be 3 numbers"),
        ({"centre_m": (50.0, 0.0, 1.0)}, "within 10 m of the origin"),
        ({"n_u": 0}, "n_u must be from 1 to 100"),
        ({"n_v": 101}, "n_v must be from 1 to 100"),
        ({"n_u": 2.5}, "n_u must be an integer"),
        ({"n_u": True}, "n_u must be an integer"),
        ({"width_m": math.inf}, "width_m must be from 0 to 4 m"),
        ({"height_m": -0.1}, "height_m must be from 0 to 4 m"),
        ({"width_m": 0.0}, "width_m must be > 0 m for n_u = 20 points"),
        ({"n_w": 3}, "depth_m must be > 0 m for n_w = 3 points"),
        ({"n_u": 100, "n_v": 100, "n_w": 2, "depth_m": 0.2}, f"at most {MAX_POINTS} per map"),
    ],
)
def test_bad_specs_raise_errors_that_name_the_field(kwargs, message):
    args = {"plane": "frontal", "centre_m": HAND, "width_m": 1.0, "height_m": 1.0, **kwargs}
    with pytest.raises(HeatmapSpecError, match=message.replace("(", r"\(")):
        HeatmapSpec(**args)


def test_heatmap_refuses_a_spec_of_the_wrong_type(drilling):
    with pytest.raises(HeatmapSpecError, match="spec must be a HeatmapSpec"):
        heatmap(drilling, {"plane": "frontal"})  # type: ignore[arg-type]


def test_colours_follow_the_legend_bands():
    for metric, bands in (
        ("endurance_s", ENDURANCE_BANDS),
        ("percent_capable", PERCENT_CAPABLE_BANDS),
    ):
        assert heatmap_legend(metric) == bands
        lowers = [b.lower for b in bands]
        assert lowers == sorted(lowers, reverse=True) and lowers[-1] == 0.0
        colours = {b.rgb for b in bands}
        assert len(colours) == len(bands) and UNREACHED_RGB not in colours
        finite = [b.lower for b in bands if math.isfinite(b.lower)]
        got = heatmap_colors(finite, metric)
        expected = [b.rgb for b in bands if math.isfinite(b.lower)]
        assert [tuple(c) for c in got] == expected
        # just below a band's lower bound falls into the next band down
        below = heatmap_colors([x - 1e-6 for x in finite[:-1]], metric)
        assert [tuple(c) for c in below] == expected[1:]
    assert tuple(heatmap_colors([math.inf], "endurance_s")[0]) == ENDURANCE_BANDS[0].rgb
    assert tuple(heatmap_colors([100.0], "percent_capable")[0]) == PERCENT_CAPABLE_BANDS[0].rgb
    assert tuple(heatmap_colors([math.nan], "percent_capable")[0]) == UNREACHED_RGB
    got = heatmap_colors([math.inf, 30.0], "endurance_s", reached=[False, True])
    assert got.dtype == np.uint8 and got.shape == (2, 3)
    assert tuple(got[0]) == UNREACHED_RGB and tuple(got[1]) == ENDURANCE_BANDS[-1].rgb


def test_colour_errors_name_the_problem():
    with pytest.raises(HeatmapSpecError, match="metric 'rula' is not one of"):
        heatmap_colors([1.0], "rula")  # type: ignore[arg-type]
    with pytest.raises(HeatmapSpecError, match="reached has 1 entries for 2 values"):
        heatmap_colors([1.0, 2.0], "endurance_s", reached=[True])


def test_a_locked_joint_is_held_at_every_point_as_assess_holds_it(drilling):
    """A posture solved with locks (the Posture tab's) keeps them over the whole map."""
    posture = PostureSpec(
        angles_deg={"r_elbow_flexion": 70.0}, solve_targets=True, locked_dofs=["r_elbow_flexion"]
    )
    locked = drilling.model_copy(update={"posture": posture})
    spec = HeatmapSpec("sagittal", HAND, width_m=0.3, height_m=0.3, n_u=2, n_v=2)
    hm = heatmap(locked, spec)
    free = heatmap(drilling, spec)
    assert not np.allclose(hm.peak_relative_load, free.peak_relative_load)
    for k in range(hm.n):
        moved = _with_target(drilling, "right_hand", hm.points_m[k])
        m = sweep_metrics(assess(moved.model_copy(update={"posture": posture}), LIVE))
        assert hm.peak_relative_load[k] == pytest.approx(m.peak_relative_load, rel=1e-9)
        assert hm.endurance_s[k] == pytest.approx(m.endurance_s, rel=1e-9)
