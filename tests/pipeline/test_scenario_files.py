import json
import math
from pathlib import Path

import pytest

from app.scenario import (
    Scenario,
    ScenarioError,
    load_scenario,
    parse_scenario_text,
    save_scenario,
    scenario_to_json,
)
from app.scenario.export_schema import SCHEMA_PATH, render_schema
from app.workstation import (
    DRILL_TIP_FROM_GRIP_M,
    FUSELAGE_POSITION_M,
    hole_normals_local,
    hole_positions_local,
)

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "assets" / "scenarios"


def _default() -> dict:
    return json.loads((SCENARIOS / "drilling.json").read_text())


@pytest.mark.parametrize("name", ["drilling.json", "drilling_180s.json"])
def test_default_scenarios_load_and_round_trip_exactly(name, tmp_path):
    loaded = load_scenario(SCENARIOS / name)
    out = save_scenario(loaded.scenario, tmp_path / name)
    again = load_scenario(out)
    assert again.scenario == loaded.scenario
    assert out.read_text() == scenario_to_json(again.scenario)  # a second save is byte-identical


def test_the_drilling_target_holds_the_drill_tip_at_a_hole():
    s = load_scenario(SCENARIOS / "drilling.json").scenario
    grip = s.task.targets["right_hand"].position_m
    centre = [FUSELAGE_POSITION_M[i] for i in range(3)]
    tips = [
        [centre[i] + p[i] - DRILL_TIP_FROM_GRIP_M * n[i] for i in range(3)]
        for p, n in zip(hole_positions_local(), hole_normals_local(), strict=True)
    ]
    holes = [[centre[i] + p[i] for i in range(3)] for p in hole_positions_local()]
    best = min(
        math.dist(grip, [h[i] + DRILL_TIP_FROM_GRIP_M * n[i] for i in range(3)])
        for h, n in zip(holes, hole_normals_local(), strict=True)
    )
    assert best < 1e-3 and tips
    assert s.task.tool.mass_kg == 5.0 and math.hypot(
        *s.task.hand_loads[0].force_N
    ) == pytest.approx(49.0)
    fus = next(o for o in s.workstation.objects if o.builtin == "fuselage_section")
    assert tuple(fus.position_m) == pytest.approx(FUSELAGE_POSITION_M)


def test_committed_json_schema_is_current():
    assert SCHEMA_PATH.read_text() == render_schema()


def _expect_error(text: str, *fragments: str, base: Path = SCENARIOS):
    with pytest.raises(ScenarioError) as info:
        parse_scenario_text(text, "study.json", base)
    message = str(info.value)
    for fragment in fragments:
        assert fragment in message, message
    return message


def _with(path: list, value) -> str:
    d = _default()
    node = d
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return json.dumps(d)


BAD_CASES = {
    "malformed JSON": ('{"name": "x",', ("invalid JSON at line 1",)),
    "wrong type": (
        _with(["worker", "strength_percentile"], "strong"),
        ("worker.strength_percentile", "valid number"),
    ),
    "missing field": (
        json.dumps({k: v for k, v in _default().items() if k != "name"}),
        ("name", "required field is missing"),
    ),
    "unknown field": (_with(["worker", "height_cm"], 180), ("worker.height_cm", "unknown field")),
    "NaN": ('{"name": "x", "worker": {"stature_m": NaN}}', ("NaN is not allowed",)),
    "negative mass": (
        _with(["task", "tool", "mass_kg"], -5.0),
        ("task.tool.mass_kg", "greater than or equal to 0"),
    ),
    "zero duration": (
        _with(["task", "schedule"], {"kind": "cycles", "n_cycles": 5, "work_s": 0, "rest_s": 30}),
        ("task.schedule.cycles.work_s", "greater than 0"),
    ),
    "huge number": (
        _with(["worker", "mass_kg"], 1e308),
        ("worker.mass_kg", "less than or equal to 200"),
    ),
    "stature out of range": (
        _with(["worker", "stature_m"], 3.1),
        ("worker.stature_m", "less than or equal to 2.3"),
    ),
    "unknown schedule kind": (
        _with(["task", "schedule"], {"kind": "weekly"}),
        ("task.schedule", "kind"),
    ),
    "bad quaternion": (
        _with(["task", "targets", "right_hand", "orientation_wxyz"], [0, 0, 0, 0]),
        ("orientation_wxyz", "unit quaternion"),
    ),
    "not an object": ("[1, 2, 3]", ("top level must be a JSON object",)),
    "unknown effector target": (
        _with(["task", "targets", "tail"], {"position_m": [0, 0, 1]}),
        ("task.targets.tail",),
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_scenarios_give_clear_messages(case):
    text, fragments = BAD_CASES[case]
    message = _expect_error(text, "study.json", *fragments)
    assert "Traceback" not in message


def test_deep_nesting_is_rejected_cleanly():
    text = '{"name": "x", "description": ' + "[" * 100000 + "]" * 100000 + "}"
    _expect_error(text, "study.json")


def test_mesh_files_must_exist_and_stay_inside_the_folder(tmp_path):
    d = _default()
    d["workstation"]["objects"] = [{"name": "panel", "file": "panel.stl"}]
    _expect_error(json.dumps(d), "workstation.objects.0", "not found", base=tmp_path)
    for path in ("../outside.stl", "/etc/passwd", "sub/../../x.stl"):
        d["workstation"]["objects"] = [{"name": "panel", "file": path}]
        _expect_error(json.dumps(d), "workstation.objects.0", "scenario's folder", base=tmp_path)
    d["workstation"]["objects"] = [{"name": "panel", "builtin": "spaceship"}]
    _expect_error(json.dumps(d), "unknown built-in", base=tmp_path)
    d["workstation"]["objects"] = [{"name": "panel", "builtin": "workbench", "file": "x.stl"}]
    _expect_error(json.dumps(d), "exactly one of builtin or file", base=tmp_path)


def test_stored_posture_names_and_limits_are_checked():
    d = _default()
    d["posture"] = {"angles_deg": {"r_wing_flap": 10.0}}
    _expect_error(json.dumps(d), "posture.angles_deg.r_wing_flap", "unknown DOF")
    d["posture"] = {"angles_deg": {"r_elbow_flexion": 200.0}}
    _expect_error(json.dumps(d), "outside the joint limits [0, 150]")


def test_load_scenario_missing_file_and_huge_file(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "nope.json")
    big = tmp_path / "big.json"
    big.write_text('{"name": "' + "x" * (6 * 1024 * 1024) + '"}')
    with pytest.raises(ScenarioError, match="at most"):
        load_scenario(big)


def test_save_is_atomic_and_leaves_no_temporary_files(tmp_path):
    s = Scenario(name="study")
    path = save_scenario(s, tmp_path / "study.json")
    assert [p.name for p in tmp_path.iterdir()] == ["study.json"]
    assert load_scenario(path).scenario == s
