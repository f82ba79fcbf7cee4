"""The HTML report and the CSV/JSON bundle: numbers, escaping, round trips, the CLI."""

import base64
import csv
import io
import json
import math
import re
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field, replace
from datetime import UTC, datetime
from html.parser import HTMLParser
from pathlib import Path

import msgspec
import pinocchio as pin
import pytest
import zstandard
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.cli import main
from app.pipeline import AssessOptions, assess
from app.pipeline.assessment_json import record_json
from app.pipeline.results import Assessment
from app.report import (
    BUNDLE_DIR,
    REPORT_FILE,
    build_report,
    bundle_files,
    bundle_zip,
    file_stem,
    report_html,
    write_bundle,
)
from app.report.svg import BarSeries, PlotError, Series, hbar_plot, line_plot, nice_ticks
from app.scenario import Scenario, load_scenario
from app.web import start_app
from app.web.scene import human_of
from app.web.wsclient import WsClient

SCENARIOS = Path(__file__).resolve().parents[2] / "assets" / "scenarios"
WHEN = datetime(2024, 5, 17, 9, 30, tzinfo=UTC)
HOSTILE = "<script>alert(\"x\")</script> & 'quoted' </td></table><img src=x onerror=alert(1)>"


# ------------------------------------------------------------------ reading the page back
class _Page(HTMLParser):
    """Tables by id (rows of cell texts, cell links), element texts by id, iframes, svgs."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.tables: dict[str, list[list[str]]] = {}
        self.links: dict[str, list[list[str | None]]] = {}
        self.texts: dict[str, str] = {}
        self.iframes: list[dict[str, str | None]] = []
        self.scripts = 0
        self._table: str | None = None
        self._in_head = False
        self._cell: list[str] | None = None
        self._href: str | None = None
        self._open_ids: list[tuple[str, str]] = []
        self._id_text: dict[str, list[str]] = {}

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "script":
            self.scripts += 1
        if tag == "iframe":
            self.iframes.append(a)
        if tag == "table" and a.get("id"):
            self._table = a["id"]
            self.tables[self._table] = []
            self.links[self._table] = []
        if self._table and tag == "thead":
            self._in_head = True
        if self._table and tag == "tbody":
            self._in_head = False
        if self._table and not self._in_head and tag == "tr":
            self.tables[self._table].append([])
            self.links[self._table].append([])
        if self._table and not self._in_head and tag == "td":
            self._cell, self._href = [], None
        if tag == "a" and self._cell is not None:
            self._href = a.get("href")
        if a.get("id") and tag not in ("table", "iframe"):
            self._open_ids.append((tag, a["id"]))
            self._id_text[a["id"]] = []

    def handle_endtag(self, tag):
        if tag == "td" and self._cell is not None and self._table:
            self.tables[self._table][-1].append("".join(self._cell).strip())
            self.links[self._table][-1].append(self._href)
            self._cell = None
        if tag == "table":
            self._table = None
        if self._open_ids and self._open_ids[-1][0] == tag:
            _, ident = self._open_ids.pop()
            self.texts[ident] = "".join(self._id_text[ident]).strip()

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)
        for _, ident in self._open_ids:
            self._id_text[ident].append(data)


def _parse(page: str) -> _Page:
    p = _Page()
    p.feed(page)
    p.close()
    return p


def _kv(p: _Page, table: str) -> dict[str, str]:
    return {row[0]: row[1] for row in p.tables[table]}


def _close(text: str, value: float, digits: int) -> bool:
    """A displayed number equals the value to its displayed precision."""
    return abs(float(text) - value) <= 0.5 * 10**-digits + 1e-9


def _endurance_ok(text: str, endurance_s: float) -> bool:
    if math.isinf(endurance_s):
        return text == "completes"
    return _close(text, endurance_s, 1)


# ------------------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def drilling() -> tuple[Scenario, Assessment, Path]:
    loaded = load_scenario(SCENARIOS / "drilling.json")
    return loaded.scenario, assess(loaded.scenario), loaded.base_dir


@pytest.fixture(scope="module")
def page(drilling) -> _Page:
    scenario, assessment, _ = drilling
    return _parse(report_html(assessment, scenario, generated_at=WHEN))


# ----------------------------------------------------------------------------- the page
def test_the_results_table_holds_every_dof_with_its_numbers(drilling, page):
    _, a, _ = drilling
    rows = page.tables["dofs"]
    assert [r[0] for r in rows] == [d.name for d in a.dofs]
    sources = {str(i + 1): r for i, r in enumerate(page.tables["strength-sources"])}
    for row, links, d in zip(rows, page.links["dofs"], a.dofs, strict=True):
        assert row[1] == d.group and row[3] == d.direction and row[9] == d.strength_confidence
        assert _close(row[2], d.torque_Nm, 2)
        assert _close(row[4], d.strength_mean_Nm, 2) and _close(row[5], d.strength_sd_Nm, 2)
        assert _close(row[6], d.worker_strength_Nm, 2)
        assert _close(row[7], 100 * d.relative_load, 1)
        assert _close(row[8], d.percent_capable, 1)
        number = row[10].strip("[]")
        assert links[10] == f"#src-{number}"
        tag, _meaning, source, dofs = sources[number][1:]
        assert (tag, source) == (d.strength_confidence, d.strength_source)
        assert d.name in dofs.split(", ")


def test_critical_joints_low_back_balance_and_posture_match_the_assessment(drilling, page):
    _, a, _ = drilling
    crit = page.tables["critical"]
    assert [r[0] for r in crit] == [j.joint for j in a.joints]
    for row, j in zip(crit, a.joints, strict=True):
        assert row[1] == j.dof and _close(row[2], 100 * j.relative_load, 1)
        assert _endurance_ok(row[3], j.ma.endurance_s)
        assert _close(row[4], 100 * j.ma.fatigue_index_end, 1)
        assert _endurance_ok(row[5], j.three_compartment.endurance_s)
        assert _close(row[6], 100 * j.three_compartment.fatigue_index_end, 1)
    lb = _kv(page, "low-back")
    assert _close(lb["L4/L5 compression (N)"], a.low_back.compression_N, 0)
    assert lb["NIOSH action limit (N)"] == "3400"
    assert lb["verdict"] == (
        "above the action limit" if a.low_back.above_action_limit else "below the action limit"
    )
    bal = _kv(page, "balance")
    assert bal["centre of mass over the feet"] == (
        "inside" if a.balance.inside_support else "OUTSIDE"
    )
    posture = _kv(page, "posture")
    assert posture["source"] == a.posture.source == "ik"
    target_errors = [r.position_m for r in a.posture.residuals.values() if r.role == "target"]
    assert _close(posture["largest target error (mm)"], 1e3 * max(target_errors), 2)
    worker = _kv(page, "worker")
    assert _close(worker["stature (m)"].split()[0], a.worker.stature_m, 3)
    assert "50th percentile" in worker["stature (m)"]
    assert _close(worker["mass (kg)"].split()[0], a.worker.mass_kg, 1)


def test_population_and_the_81_subgroups(drilling, page):
    _, a, _ = drilling
    pop = a.population
    assert pop is not None
    summary = _kv(page, "population")
    assert _close(summary["% who complete the schedule"], pop.percent_complete, 1)
    assert summary["simulated workers"] == str(pop.n_workers)
    rows = page.tables["subgroups"]
    assert len(rows) == 81 == len(pop.subgroups)
    for row, s in zip(rows, pop.subgroups, strict=True):
        assert row[:4] == [s.height, s.weight, s.strength, s.fatigue_resistance]
        assert _close(row[6], s.torque_Nm, 2) and _close(row[9], 100 * s.relative_load, 1)
        assert _endurance_ok(row[10], s.endurance_s)
    grid = page.tables["torque-grid"]
    for row, torques in zip(grid, pop.torque_grid_Nm, strict=True):
        assert all(_close(t, v, 2) for t, v in zip(row[1:], torques, strict=True))


def test_task_warnings_assumptions_and_header(drilling, page):
    scenario, a, _ = drilling
    assert page.texts["scenario-name"] == scenario.name
    assert page.texts["description"] == scenario.description
    assert page.texts["generated"] == WHEN.isoformat(timespec="seconds")
    assert page.texts["schedule"].startswith("5 × (60 s work + 30 s rest), 450 s")
    [target] = page.tables["task-targets"]
    assert target[0] == "right_hand" and target[1] == "(0.380, -0.200, 1.250)"
    assert _kv(page, "task-tool")["mass (kg)"] == "5"
    assert page.tables["task-loads"] == [["right_hand", "(49.0, 0.0, 0.0)", "(0.00, 0.00, 0.00)"]]
    assert page.tables["warnings"] == [[w.code, w.message] for w in a.warnings]
    fatigue = _kv(page, "fatigue-assumptions")
    assert fatigue["recovery rate R (1/min)"].startswith("0.1: an assumption")
    used = {(r[1], r[3]) for r in page.tables["strength-sources"]}
    assert used == {(d.strength_confidence, d.strength_source) for d in a.dofs}
    assert "validated for static or slow tasks" in page.texts["limitations"]
    assert page.scripts == 0 and not page.iframes  # no scene asked for


def test_the_plots_are_inline_svg_of_the_assessment(drilling):
    scenario, a, _ = drilling
    page = report_html(a, scenario, generated_at=WHEN)
    svgs = re.findall(r"<svg .*?</svg>", page, flags=re.S)
    trees = [ET.fromstring(s) for s in svgs]  # well-formed XML
    ns = "{http://www.w3.org/2000/svg}"
    lines = [t for t in trees if "line-plot" in t.get("class", "")]
    assert len(lines) == len(a.joints)
    for tree, j in zip(lines, a.joints, strict=True):
        polys = tree.findall(f"{ns}polyline")
        assert [p.get("data-label") for p in polys] == [
            "Ma capacity",
            "3CC capacity",
            "relative load",
        ]
        assert len(polys[0].get("points").split()) == len(j.t_s)
    [hist] = [t for t in trees if "histogram" in t.get("class", "")]
    counts = [int(r.get("data-count")) for r in hist.findall(f"{ns}rect[@class='bin']")]
    assert a.population is not None
    assert sum(counts) == sum(1 for e in a.population.endurance_s if math.isfinite(e))
    [bars] = [t for t in trees if "bar-plot" in t.get("class", "")]
    torque = {
        r.get("data-category"): float(r.get("data-value"))
        for r in bars.findall(f"{ns}rect[@class='bar']")
        if r.get("data-series") == "|torque| (N·m)"
    }
    assert torque == pytest.approx({d.name: abs(d.torque_Nm) for d in a.dofs}, rel=1e-5)


def test_every_user_string_is_escaped(drilling):
    scenario, _, _ = drilling
    tool = scenario.task.tool
    assert tool is not None
    hostile = scenario.model_copy(
        update={
            "name": HOSTILE,
            "description": HOSTILE,
            "task": scenario.task.model_copy(
                update={"tool": tool.model_copy(update={"name": HOSTILE})}
            ),
        }
    )
    a = assess(hostile, AssessOptions(population=False))
    fake_scene = (
        "<html><body><script>window.x = \"a\" + 'b' && 1 < 2;</script></iframe></body></html>"
    )
    page = report_html(a, hostile, scene_html=fake_scene, generated_at=WHEN)
    assert "<script" not in page and "<img" not in page
    parsed = _parse(page)
    assert parsed.scripts == 0
    assert parsed.texts["scenario-name"] == HOSTILE and parsed.texts["description"] == HOSTILE
    assert _kv(parsed, "task-tool")["name"] == HOSTILE
    [frame] = parsed.iframes
    assert frame["srcdoc"] == fake_scene  # the scene page survives the attribute exactly
    assert frame["sandbox"] == "allow-scripts"
    stem = file_stem(hostile)
    assert re.fullmatch(r"[a-z0-9]+(-[a-z0-9]+)*", stem) and len(stem) <= 60
    assert stem.startswith("script-alert-x-script-quoted")


def test_optional_scores_render_only_when_present(drilling):
    scenario, a, _ = drilling

    @dataclass(frozen=True)
    class WithScores(Assessment):
        scores: dict = field(default_factory=dict)

    fields = {f: getattr(a, f) for f in a.__dataclass_fields__}
    fields["scores"] = {"rula": {"grand_score": 5, "note": "<b>act</b>"}}
    scored = WithScores(**fields)
    with_scores = _parse(report_html(scored, scenario, generated_at=WHEN))
    assert (
        "grand_score" in with_scores.texts["scores"] and "<b>act</b>" in with_scores.texts["scores"]
    )
    unscored = replace(a, scores=None)  # assess() always scores now
    assert "scores" not in _parse(report_html(unscored, scenario, generated_at=WHEN)).texts


def _scene_messages(scene_page: str) -> list[dict]:
    """Decode the scene that viser's as_html() inlines (base64 of zstd of msgpack)."""
    data = re.search(r'__VISER_EMBED_DATA__="([^"]+)"', scene_page)
    assert data
    raw = base64.b64decode(data.group(1))
    inner = zstandard.ZstdDecompressor().decompressobj().decompress(raw[8:])
    n = int.from_bytes(inner[:8], "little")
    return [m for _t, m in msgspec.msgpack.decode(inner[8 : 8 + n])["messages"]]


def test_the_embedded_scene_draws_the_designer_scene_without_gizmos(drilling):
    scenario, a, base_dir = drilling
    page = build_report(a, scenario, base_dir, generated_at=WHEN)
    [frame] = _parse(page).iframes
    scene = frame["srcdoc"]
    assert scene is not None and scene.startswith("<!") and "__VISER_EMBED_DATA__" in scene
    messages = _scene_messages(scene)
    added = {m["name"] for m in messages if m["type"] in ("FrameMessage", "MeshMessage")}
    human = human_of(scenario.worker)
    assert {f"/human/{seg.name}" for seg in human.segments} <= added
    assert {"/workstation/object_0", "/workstation/object_1", "/tool/mesh"} <= added
    assert not any(m["type"] == "TransformControlsMessage" for m in messages)
    # the human stands in the assessed posture: the last pose of a segment is its FK placement
    data = human.model.createData()
    pin.framesForwardKinematics(human.model, data, a.q)
    for seg in human.segments:
        [*_, last] = [
            m
            for m in messages
            if m["type"] == "SetPositionMessage" and m["name"] == f"/human/{seg.name}"
        ]
        expected = data.oMf[human.frame_id(seg.name)].translation
        assert list(last["position"]) == pytest.approx(list(expected), abs=1e-6)
    labels = {
        m["updates"]["text"]
        for m in messages
        if m["type"] == "SceneNodeUpdateMessage"
        and "text" in m.get("updates", {})
        and m["name"].startswith("/labels/")  # the joint labels (not the hole numbers)
    }
    assert labels == {f"{j.joint} {100 * j.relative_load:.0f} %" for j in a.joints}


# ----------------------------------------------------------------------------- bundle
def test_the_bundle_round_trips(drilling, tmp_path):
    scenario, a, _ = drilling
    written = write_bundle(a, scenario, tmp_path)
    names = {p.name for p in written}
    assert names == {
        "assessment.json",
        "scenario.json",
        "dofs.csv",
        "critical.csv",
        "fatigue_curves.csv",
        "population.csv",
        "subgroups.csv",
        "README.txt",
    }
    assert json.loads((tmp_path / "assessment.json").read_text()) == record_json(a)
    assert load_scenario(tmp_path / "scenario.json").scenario == scenario

    def rows(name):
        return list(csv.DictReader(io.StringIO((tmp_path / name).read_text())))

    dofs = rows("dofs.csv")
    for row, d in zip(dofs, a.dofs, strict=True):
        doc = record_json(d)
        assert row["name"] == d.name and row["strength_source"] == d.strength_source
        assert float(row["torque_Nm"]) == doc["torque_Nm"]
        assert float(row["percent_capable"]) == doc["percent_capable"]
    critical = rows("critical.csv")
    assert [r["joint"] for r in critical] == [j.joint for j in a.joints]
    for r, j in zip(critical, a.joints, strict=True):
        assert (r["ma_endurance_s"] == "") == math.isinf(j.ma.endurance_s)
        if r["ma_endurance_s"]:
            assert float(r["ma_endurance_s"]) == pytest.approx(j.ma.endurance_s, abs=1e-3)
    curves = rows("fatigue_curves.csv")
    assert len(curves) == sum(len(j.t_s) for j in a.joints)
    first = [r for r in curves if r["joint"] == a.joints[0].joint]
    assert [float(r["capacity_ma"]) for r in first] == pytest.approx(a.joints[0].capacity, abs=1e-6)
    assert a.population is not None
    pop = rows("population.csv")
    assert len(pop) == a.population.n_workers
    done = sum(r["completes"] == "true" for r in pop)
    assert 100 * done / len(pop) == pytest.approx(a.population.percent_complete, abs=1e-9)
    for r, e in zip(pop[:200], a.population.endurance_s[:200], strict=True):
        assert (r["endurance_s"] == "") == math.isinf(e)
    subgroups = rows("subgroups.csv")
    assert [r["height"] for r in subgroups] == [s.height for s in a.population.subgroups]
    readme = (tmp_path / "README.txt").read_text()
    for name in names - {"README.txt"}:
        assert f"{name}: " in readme


def test_the_zip_holds_the_same_files(drilling):
    scenario, a, _ = drilling
    files = bundle_files(a, scenario)
    with zipfile.ZipFile(io.BytesIO(bundle_zip(a, scenario))) as zf:
        assert zf.testzip() is None
        assert {n: zf.read(n).decode() for n in zf.namelist()} == {
            f"{BUNDLE_DIR}/{k}": v for k, v in files.items()
        }


def test_without_population_the_population_files_and_tables_are_left_out(drilling):
    scenario, _, _ = drilling
    a = assess(scenario, AssessOptions(population=False))
    assert {"population.csv", "subgroups.csv"}.isdisjoint(bundle_files(a, scenario))
    page = _parse(report_html(a, scenario, generated_at=WHEN))
    assert "population" not in page.tables and "subgroups" not in page.tables


@st.composite
def _scenarios(draw):
    schedule = draw(
        st.sampled_from(
            [
                {"kind": "cycles", "n_cycles": 2, "work_s": 30.0, "rest_s": 10.0},
                {"kind": "continuous", "duration_s": 60.0},
                {
                    "kind": "segments",
                    "segments": [{"kind": "work", "duration_s": 5.0, "load_fraction": 0.5}] * 60
                    + [{"kind": "rest", "duration_s": 5.0}],
                },
            ]
        )
    )
    task: dict = {"schedule": schedule}
    if draw(st.booleans()):
        task["targets"] = {
            "left_hand": {
                "position_m": [draw(st.floats(0.0, 0.9)), 0.25, draw(st.floats(0.4, 2.1))]
            }
        }
    if draw(st.booleans()):
        task["tool"] = {
            "name": draw(st.text(max_size=20)) or "t",
            "mass_kg": draw(st.floats(0, 20)),
        }
    doc = {
        "name": draw(st.text(min_size=1, max_size=40)),
        "description": draw(st.text(max_size=60)),
        "worker": {"sex": draw(st.sampled_from(["male", "female"]))},
        "task": task,
        "population": {"n_workers": 50, "subgroups": draw(st.booleans())},
    }
    if "targets" not in task and draw(st.booleans()):
        doc["posture"] = {"angles_deg": {"r_shoulder_flexion": draw(st.floats(0, 120))}}
    return Scenario.model_validate(doc), draw(st.booleans())


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_scenarios())
def test_any_valid_scenario_gives_a_well_formed_report_and_bundle(case):
    scenario, population = case
    a = assess(scenario, AssessOptions(population=population))
    page = report_html(a, scenario, generated_at=WHEN)
    parsed = _parse(page)
    assert parsed.scripts == 0 and parsed.texts["scenario-name"] == scenario.name.strip()
    assert len(parsed.tables["dofs"]) == 28
    assert parsed.tables["warnings"] == [[w.code, w.message.strip()] for w in a.warnings]
    for svg in re.findall(r"<svg .*?</svg>", page, flags=re.S):
        ET.fromstring(svg)
    files = bundle_files(a, scenario)
    assert json.loads(files["assessment.json"]) == record_json(a)
    assert Scenario.model_validate_json(files["scenario.json"]) == scenario
    assert ("population.csv" in files) == population


# ------------------------------------------------------------------------------- svg
def test_nice_ticks_cover_the_range_with_round_steps():
    for lo, hi in [(0.0, 1.0), (0.0, 450.0), (-3.2, 17.9), (12.5, 12.75), (0.0, 9.6e4)]:
        ticks = nice_ticks(lo, hi)
        steps = {round(b - a, 12) for a, b in zip(ticks, ticks[1:], strict=False)}
        assert len(steps) == 1
        step = steps.pop()
        mantissa = step / 10 ** math.floor(math.log10(step))
        assert round(mantissa, 9) in (1.0, 2.0, 5.0)
        assert lo <= ticks[0] < lo + step and hi - step < ticks[-1] <= hi + 1e-9
    with pytest.raises(PlotError, match="hi > lo"):
        nice_ticks(1.0, 1.0)


def test_line_plot_maps_the_data_range_onto_the_plot_area():
    svg = line_plot(
        [Series("a & <b>", [0.0, 5.0, 10.0], [0.0, 0.5, 1.0])],
        title="t <x>",
        x_label="s",
        y_label="y",
        y_range=(0.0, 1.0),
    )
    tree = ET.fromstring(svg)
    ns = "{http://www.w3.org/2000/svg}"
    [poly] = tree.findall(f"{ns}polyline")
    assert poly.get("data-label") == "a & <b>" and tree.find(f"{ns}title").text == "t <x>"
    pts = [tuple(map(float, p.split(","))) for p in poly.get("points").split()]
    frame = tree.find(f"{ns}rect")
    x0, y0 = float(frame.get("x")), float(frame.get("y"))
    w, h = float(frame.get("width")), float(frame.get("height"))
    assert pts[0] == pytest.approx((x0, y0 + h), abs=0.01)  # (0, 0): bottom left
    assert pts[2] == pytest.approx((x0 + w, y0), abs=0.01)  # (10, 1): top right
    assert pts[1] == pytest.approx((x0 + w / 2, y0 + h / 2), abs=0.01)
    with pytest.raises(PlotError, match="2 x values but 3 y values"):
        line_plot([Series("s", [0, 1], [0, 1, 2])], title="", x_label="", y_label="")


def test_bars_grow_from_zero_in_proportion_to_their_value():
    tree = ET.fromstring(
        hbar_plot(["a", "b"], [BarSeries("v", [2.0, -1.0])], title="t", x_label="x")
    )
    ns = "{http://www.w3.org/2000/svg}"
    a, b = tree.findall(f"{ns}rect[@class='bar']")
    assert float(a.get("width")) == pytest.approx(2 * float(b.get("width")), rel=1e-3)
    assert float(b.get("x")) + float(b.get("width")) == pytest.approx(float(a.get("x")), abs=0.02)
    with pytest.raises(PlotError, match="1 values for 2 categories"):
        hbar_plot(["a", "b"], [BarSeries("v", [1.0])], title="t", x_label="x")


# ------------------------------------------------------------------------------- CLI
def test_cli_report_writes_the_page_and_the_bundle(tmp_path, capsys):
    out = tmp_path / "new" / "report"
    code = main(
        [
            "report",
            str(SCENARIOS / "drilling.json"),
            "--out",
            str(out),
            "--no-population",
            "--no-scene",
        ]
    )
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert captured.out.strip() == str(out / REPORT_FILE)
    page = _parse((out / REPORT_FILE).read_text())
    assert len(page.tables["dofs"]) == 28 and not page.iframes
    bundle = out / BUNDLE_DIR
    assert (bundle / "scenario.json").is_file() and not (bundle / "population.csv").exists()
    doc = json.loads((bundle / "assessment.json").read_text())
    assert doc["population"] is None and len(doc["dofs"]) == 28


def test_cli_report_with_the_scene_keeps_stdout_clean(tmp_path, capsys):
    code = main(
        ["report", str(SCENARIOS / "drilling_180s.json"), "--out", str(tmp_path), "--no-population"]
    )
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert captured.out == f"{tmp_path / REPORT_FILE}\n"  # viser's banner is not on stdout
    [frame] = _parse((tmp_path / REPORT_FILE).read_text()).iframes
    assert "__VISER_EMBED_DATA__" in (frame["srcdoc"] or "")


def test_cli_report_bad_input_exits_2_with_a_message(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x", "worker": {"mass_kg": -1}}')
    assert main(["report", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "worker.mass_kg" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()
    assert main(["report", str(tmp_path / "missing.json"), "--out", str(tmp_path / "o")]) == 2
    assert "cannot read" in capsys.readouterr().err
    existing = tmp_path / "a_file"
    existing.write_text("keep me")
    assert main(["report", str(SCENARIOS / "drilling.json"), "--out", str(existing)]) == 2
    assert "is an existing file" in capsys.readouterr().err
    assert existing.read_text() == "keep me"
    with pytest.raises(SystemExit) as usage:
        main(["report", str(SCENARIOS / "drilling.json")])
    assert usage.value.code == 2 and "--out" in capsys.readouterr().err


# ---------------------------------------------------------------------------- web UI
def _download(client: WsClient, suffix: str, start: int) -> tuple[str, bytes]:
    head = client.wait_for(
        lambda m: m["type"] == "FileTransferStartDownload" and m["filename"].endswith(suffix),
        60,
        start=start,
    ).message
    uuid, n = head["transfer_uuid"], head["part_count"]
    client.wait_for(
        lambda m: (
            m["type"] == "FileTransferPart"
            and m["transfer_uuid"] == uuid
            and m["part_index"] == n - 1
        ),
        60,
        start=start,
    )
    parts = sorted(
        (m["part_index"], m["content"])
        for m in client.messages(start)
        if m["type"] == "FileTransferPart" and m["transfer_uuid"] == uuid
    )
    content = b"".join(c for _, c in parts)
    assert len(content) == head["size_bytes"]
    return head["filename"], content


def test_the_study_panel_exports_the_report_and_the_bundle(tmp_path):
    server, app = start_app(None, tmp_path / "studies", port=0)
    client = None
    try:
        shown = app.wait_for_version(0, 60, population=True).assessment
        client = WsClient(server.get_port())
        for button, suffix in (
            (app.study_panel.export_report, "-report.html"),
            (app.study_panel.export_bundle, "-bundle.zip"),
        ):
            start = client.count()
            client.send(
                {"type": "GuiUpdateMessage", "uuid": button._impl.uuid, "updates": {"value": True}}
            )
            name, content = _download(client, suffix, start)
            assert name == file_stem(app.state.scenario) + suffix
            if suffix.endswith(".html"):
                page = _parse(content.decode("utf-8"))
                assert [r[0] for r in page.tables["dofs"]] == [d.name for d in shown.dofs]
                assert all(
                    _close(r[2], d.torque_Nm, 2)
                    for r, d in zip(page.tables["dofs"], shown.dofs, strict=True)
                )
                assert len(page.tables["subgroups"]) == 81 and len(page.iframes) == 1
            else:
                with zipfile.ZipFile(io.BytesIO(content)) as zf:
                    doc = json.loads(zf.read(f"{BUNDLE_DIR}/assessment.json"))
                assert doc == record_json(shown)  # the re-assessed study equals the one shown
    finally:
        if client is not None:
            client.close()
        app.stop()
        server.stop()


def test_cli_report_lists_the_recorded_motions_coded_warnings(tmp_path, capsys):
    real = Path(__file__).resolve().parents[2] / ".." / "shared" / "realdata" / "motion"
    (tmp_path / "walk.bvh").write_bytes((real / "cmu_12_01_walk.bvh").read_bytes())
    doc = json.loads((SCENARIOS / "drilling.json").read_text())
    doc["task"]["motion"] = {"file": "walk.bvh"}
    (tmp_path / "study.json").write_text(json.dumps(doc))
    out = tmp_path / "report"
    code = main(
        ["report", str(tmp_path / "study.json"), "--out", str(out), "--no-population", "--no-scene"]
    )
    captured = capsys.readouterr()
    assert code == 0, captured.err
    html = (out / REPORT_FILE).read_text()
    assert "motion_rest_frames_dropped" in html and "quasi_static" in html
    assert "Recorded motion: " in html
