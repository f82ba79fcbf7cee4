"""Screenshots: a 5th-percentile woman and a 95th-percentile man differ in silhouette as their
ANSUR II body dimensions predict.

Each body is drawn alone on a plain viser server (no grid, a white background) and seen from the
front by the same fixed camera, 8 m away with a 16 degree field of view (near-orthographic: a
depth of 0.15 m changes the scale by under 2 %). The arms point forward (shoulder flexion 90
degrees) so no arm crosses the rows measured. Widths in pixels are the counts of non-background
pixels per row (mean of 5 rows) at the chest (ANSUR chest height), the hips (buttock height)
and mid-thigh, each row found by projecting its world height with the page's own camera.

The prediction for each width is the union of the posed meshes' horizontal cross-sections at
that height (orthographic silhouette). Tolerance on every man/woman ratio: 4 %, since each width
of about 100 px has up to one antialiased pixel at either edge (2 % per width, so at most 4 %
on a ratio), and the depth differences add under 1 %. Chest and hip ratios must also match
the ratios of the ANSUR II chest and hip breadths within 6 % (the cross-section between two rings
of the loft is linear, and the thigh tops reach the hip row).
"""

import io

import numpy as np
import pytest
import trimesh
import viser
from PIL import Image

from human_model import Anthropometry, HumanModel
from human_model.body_shape import BodyShape
from human_model.kinematics import KinematicSnapshot
from human_model.meshes import segment_meshes
from human_model.transforms import rotation_to_wxyz

pytestmark = pytest.mark.e2e

VIEWPORT = {"width": 600, "height": 900}
CAMERA_POSITION = (8.0, 0.0, 1.0)
CAMERA_LOOK_AT = (0.0, 0.0, 1.0)
FOV_DEG = 16.0
BODY_RGB = (190, 90, 60)
TIMEOUT_MS = 60_000
RATIO_TOL = 0.04
TABLE_TOL = 0.06

JS_ROW = """(z) => { const m = window.__viserMutable, o = m.nodeRefFromName['/probe'];
  const V = o.position.constructor; const v = new V(0, 0, z);
  o.localToWorld(v); v.project(m.camera);
  const r = document.querySelector('canvas').getBoundingClientRect();
  return r.top + (1 - v.y) / 2 * r.height; }"""


def _posture(human: HumanModel) -> np.ndarray:
    q = human.q_neutral()
    return human.with_angles(
        q,
        {
            **{f"{s}_shoulder_flexion": np.radians(90.0) for s in ("r", "l")},
            **{f"{s}_shoulder_abduction": 0.0 for s in ("r", "l")},
            **{f"{s}_elbow_flexion": 0.0 for s in ("r", "l")},
        },
    )


def _posed(human: HumanModel, q: np.ndarray) -> dict[str, trimesh.Trimesh]:
    kin = KinematicSnapshot.from_q(human, q)
    out = {}
    for name, mesh in segment_meshes(human).items():
        m = mesh.copy()
        m.apply_transform(kin.frame(name).homogeneous)
        out[name] = m
    return out


def _rows_m(human: HumanModel, q: np.ndarray) -> dict[str, float]:
    """World heights of the measured rows: chest, buttocks (hips), mid-thigh."""
    shape = BodyShape.from_anthropometry(human.anthropometry)
    kin = KinematicSnapshot.from_q(human, q)
    pelvis_z = float(q[2])  # the pelvis origin lies between the hip joint centres
    hip_h = human.dimensions.lengths_m["hip_height"]
    knee_z = float(kin.joint("r_knee_flexion").translation[2])
    return {
        "chest": pelvis_z + shape.chest_height_m - hip_h,
        "hips": pelvis_z + shape.buttock_height_m - hip_h,
        "thighs": 0.5 * (pelvis_z + knee_z),
    }


def _silhouette_width_m(posed: dict[str, trimesh.Trimesh], z: float) -> float:
    """Length of the union of the meshes' y-extents where the plane at height z cuts them."""
    intervals = []
    for mesh in posed.values():
        section = mesh.section(plane_origin=[0.0, 0.0, z], plane_normal=[0.0, 0.0, 1.0])
        if section is None:
            continue
        for loop in section.discrete:
            intervals.append((float(loop[:, 1].min()), float(loop[:, 1].max())))
    intervals.sort()
    total, end = 0.0, -np.inf
    for lo, hi in intervals:
        if hi > end:
            total += hi - max(lo, end)
            end = hi
    return total


def _serve(human: HumanModel, q: np.ndarray) -> viser.ViserServer:
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    server.scene.set_up_direction("+z")
    server.initial_camera.position = CAMERA_POSITION
    server.initial_camera.look_at = CAMERA_LOOK_AT
    server.initial_camera.fov = np.radians(FOV_DEG)
    server.scene.add_frame("/probe", show_axes=False)
    kin = KinematicSnapshot.from_q(human, q)
    for name, mesh in segment_meshes(human).items():
        pl = kin.frame(name)
        server.scene.add_frame(
            f"/human/{name}",
            show_axes=False,
            position=pl.translation,
            wxyz=rotation_to_wxyz(pl.rotation),
        )
        server.scene.add_mesh_simple(
            f"/human/{name}/mesh",
            vertices=np.asarray(mesh.vertices, dtype=np.float32),
            faces=np.asarray(mesh.faces, dtype=np.uint32),
            color=BODY_RGB,
        )
    return server


def _shoot(browser_context, human, q, path):
    """Screenshot of the body alone; returns (body mask, row of each world height)."""
    server = _serve(human, q)
    page = browser_context.new_page()
    try:
        page.set_viewport_size(VIEWPORT)
        page.goto(f"http://127.0.0.1:{server.get_port()}/")
        page.wait_for_function(
            "() => (window.__viserTestpoints?.rendererInfo?.render?.triangles ?? 0) > 10000",
            timeout=TIMEOUT_MS,
        )
        page.wait_for_function(
            "() => window.__viserMutable?.nodeRefFromName?.['/probe'] != null", timeout=TIMEOUT_MS
        )
        page.wait_for_timeout(2500)  # the fade-in and SwiftShader's first frames
        png = page.screenshot(path=str(path))
        rows = {k: page.evaluate(JS_ROW, z) for k, z in _rows_m(human, q).items()}
        floor_row = page.evaluate(JS_ROW, 0.0)
        top_row = page.evaluate(JS_ROW, human.anthropometry.stature_m)
    finally:
        page.close()
        server.stop()
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    body = np.abs(img - np.array([255, 255, 255])).max(axis=2) > 40
    return body, rows, (floor_row, top_row)


def _row_width_px(body: np.ndarray, row: float) -> float:
    r = round(row)
    return float(body[r - 2 : r + 3].sum(axis=1).mean())


def test_the_two_workers_differ_in_silhouette_as_their_dimensions_predict(
    browser_context, tmp_path
):
    workers = {
        "woman_p5": Anthropometry.from_percentiles("female", 5.0),
        "man_p95": Anthropometry.from_percentiles("male", 95.0),
    }
    measured, predicted, shapes = {}, {}, {}
    for tag, anth in workers.items():
        human = HumanModel.from_anthropometry(anth)
        q = _posture(human)
        body, rows, (floor_row, top_row) = _shoot(
            browser_context, human, q, tmp_path / f"{tag}.png"
        )
        # the body fills a plausible share of the frame: its pixel rows span floor to vertex ...
        ys = np.nonzero(body[:, 80:-80].any(axis=1))[0]  # not the axes gizmo (bottom left)
        height_px = floor_row - top_row
        assert 0.45 * VIEWPORT["height"] < height_px < 0.98 * VIEWPORT["height"]
        assert ys.max() == pytest.approx(floor_row, abs=0.02 * height_px)
        assert 0.03 < body.mean() < 0.4
        px_per_m = height_px / anth.stature_m
        posed = _posed(human, q)
        measured[tag] = {k: _row_width_px(body, r) for k, r in rows.items()}
        predicted[tag] = {k: _silhouette_width_m(posed, z) for k, z in _rows_m(human, q).items()}
        shapes[tag] = BodyShape.from_anthropometry(anth)
        # ... and each width in pixels is the mesh's width at the camera's scale
        for k in rows:
            assert measured[tag][k] == pytest.approx(predicted[tag][k] * px_per_m, rel=0.06), (
                tag,
                k,
            )
    w, m = "woman_p5", "man_p95"
    for k in ("chest", "hips", "thighs"):
        ratio_px = measured[m][k] / measured[w][k]
        assert ratio_px == pytest.approx(predicted[m][k] / predicted[w][k], rel=RATIO_TOL), k
        assert ratio_px > 1.05, k  # the man is visibly broader everywhere
    for k, dim in (("chest", "chest_breadth_m"), ("hips", "hip_breadth_m")):
        table = getattr(shapes[m], dim) / getattr(shapes[w], dim)
        assert measured[m][k] / measured[w][k] == pytest.approx(table, rel=TABLE_TOL), k
