"""A stored posture solved with locks (``posture.solve_targets``, ``posture.locked_dofs``).

What the Posture panel saves: the designer set the elbow, locked it, and the IK meets the
drilling target with the other joints. Checked against independent computations: the locked
angle is exactly the stored one, the target is met, the torques are those of
``static_analysis`` at the assessed posture, a JSON round trip of the scenario gives the same
assessment, the population grid and predict mode keep the lock, and the report and the JSON
say which joints were locked.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from app.pipeline import AssessOptions, assess
from app.pipeline.assessment import task_loads
from app.pipeline.assessment_json import record_json
from app.pipeline.worker_profile import human_for, resolve_worker
from app.report import task_sections
from app.scenario import ScenarioError, load_scenario, parse_scenario_text, scenario_to_json
from human_model.dynamics import static_analysis

SCENARIOS = Path(__file__).resolve().parents[2] / "assets" / "scenarios"
ELBOW_DEG = 70.0


@pytest.fixture(scope="module")
def drilling():
    return load_scenario(SCENARIOS / "drilling.json").scenario


def _with_posture(scenario, posture, **task):
    doc = json.loads(scenario_to_json(scenario))
    doc["posture"] = posture
    doc["task"].update(task)
    return parse_scenario_text(json.dumps(doc), "locked", SCENARIOS).scenario


def _locked(drilling, **task):
    posture = {
        "angles_deg": {"r_elbow_flexion": ELBOW_DEG},
        "solve_targets": True,
        "locked_dofs": ["r_elbow_flexion"],
    }
    return _with_posture(drilling, posture, **task)


def test_the_locked_elbow_is_held_and_the_target_met_by_the_other_joints(drilling):
    free = assess(drilling, AssessOptions(population=False))
    scenario = _locked(drilling)
    got = assess(scenario, AssessOptions(population=False))
    assert got.posture.source == "ik" and got.posture.locked_dofs == ("r_elbow_flexion",)
    assert got.posture.angles_deg["r_elbow_flexion"] == pytest.approx(ELBOW_DEG, abs=1e-12)
    assert abs(free.posture.angles_deg["r_elbow_flexion"] - ELBOW_DEG) > 5.0
    human = human_for(resolve_worker(scenario.worker).anthropometry)
    hand = human.effector_placement(got.q, "right_hand").translation
    np.testing.assert_allclose(hand, scenario.task.targets["right_hand"].position_m, atol=1e-3)
    static = static_analysis(human, got.q, task_loads(scenario.task))
    for row in got.dofs:
        assert row.torque_Nm == pytest.approx(static.torques[row.name])
    elbow = next(r for r in got.dofs if r.name == "r_elbow_flexion")
    elbow_free = next(r for r in free.dofs if r.name == "r_elbow_flexion")
    assert elbow.torque_Nm != pytest.approx(elbow_free.torque_Nm, rel=1e-3)


def test_a_saved_locked_posture_reassesses_to_the_same_result(drilling):
    scenario = _locked(drilling)
    again = parse_scenario_text(scenario_to_json(scenario), "again", SCENARIOS).scenario
    assert again == scenario
    a = assess(scenario, AssessOptions(population=False))
    b = assess(again, AssessOptions(population=False))
    assert record_json(a) == record_json(b)
    assert record_json(a)["posture"]["locked_dofs"] == ["r_elbow_flexion"]


def test_the_population_grid_and_predict_mode_keep_the_lock(drilling):
    full = assess(_locked(drilling))
    assert full.posture.angles_deg["r_elbow_flexion"] == pytest.approx(ELBOW_DEG, abs=1e-12)
    assert full.population is not None
    predicted = assess(_locked(drilling, posture_mode="predict"), AssessOptions(population=False))
    assert predicted.posture.source == "predicted"
    assert predicted.posture.angles_deg["r_elbow_flexion"] == pytest.approx(ELBOW_DEG, abs=1e-12)


def test_without_solve_targets_the_angles_are_the_posture(drilling):
    stored = _with_posture(
        drilling,
        {"angles_deg": {"r_elbow_flexion": ELBOW_DEG}, "locked_dofs": ["r_elbow_flexion"]},
    )
    got = assess(stored, AssessOptions(population=False))
    assert got.posture.source == "stored"
    assert got.posture.angles_deg["r_shoulder_flexion"] == pytest.approx(0.0, abs=1e-9)


def test_the_report_names_the_locked_joints(drilling):
    got = assess(_locked(drilling), AssessOptions(population=False))
    assert "r_elbow_flexion" in task_sections.posture_section(got)


@pytest.mark.parametrize(
    ("posture", "message"),
    [
        (
            {"angles_deg": {}, "solve_targets": True, "locked_dofs": ["r_elbow_flexion"]},
            r"'r_elbow_flexion' has no angle in angles_deg",
        ),
        (
            {"angles_deg": {"r_elbo": 10.0}, "solve_targets": True, "locked_dofs": ["r_elbo"]},
            r"posture.angles_deg.r_elbo: unknown DOF",
        ),
    ],
)
def test_bad_locks_are_refused_with_where_and_what(drilling, posture, message):
    doc = json.loads(scenario_to_json(drilling))
    doc["posture"] = posture
    with pytest.raises(ScenarioError, match=message):
        parse_scenario_text(json.dumps(doc), "bad", SCENARIOS)
