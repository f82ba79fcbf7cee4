"""Workstation meshes: the built-in objects and safe loading of mesh files.

Built-in meshes are made with trimesh in their own local frame (metres, +z up):

- ``fuselage_section``: a 120 degree arc of an aircraft fuselage barrel, radius 1.98 m (about an
  A320's), 1.2 m long, axis along local y, the arc facing local -x (toward the worker);
- ``fuselage_junction_holes``: the rivet holes of the orbital junction (local y = 0) on that arc,
  every 4 degrees, as dark discs through the skin that stand out of both its faces
  (:mod:`app.junction_holes`: numbering, the hole being drilled);
- ``drill``: a 5 kg class pistol drill in the hand frame: grip in the fist, motor and chuck above
  the index finger, bit distal along the forearm (:mod:`app.drill_mesh`);
- ``workbench``: a 1.2 x 0.7 m bench, top at 0.9 m;
- ``platform`` and ``foot_markings``: a floor plate and foot outlines at floor level
  (:mod:`app.floor_plate`).

CAD files come in through :func:`import_cad` (:mod:`app.cad`): units, axes, named parts.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import trimesh

import app.cad as _cad
from app.cad import (
    CAD_SUFFIXES,
    CadWarning,
    ImportedCad,
    MeshError,
    UnitChoice,
    import_cad,
    import_cad_bytes,
    import_cad_cached,
)
from app.cad.importer import UpChoice
from app.cad.topology import edge_topology, merge_vertices
from app.drill_mesh import DRILL_TIP_FROM_GRIP_M, drill_mesh
from app.floor_plate import foot_markings_mesh, platform_mesh
from app.junction_holes import (
    FUSELAGE_RADIUS_M,
    HOLE_ARC_DEG,
    HOLE_RADIUS_M,
    HOLE_SPACING_DEG,
    SKIN_THICKNESS_M,
    hole_angles_deg,
    hole_normals_local,
    hole_positions_local,
)

FUSELAGE_LENGTH_M = 1.2
FUSELAGE_POSITION_M = (0.68 + FUSELAGE_RADIUS_M, -0.2, 1.25)
"""Where the default scenarios put the fuselage section: the skin at 0.68 m in front of the
worker, 1.25 m up, the junction 0.2 m to the worker's right."""
MAX_MESH_BYTES = _cad.MAX_MESH_BYTES
"""Largest mesh file accepted, bytes."""
MAX_MESH_FACES = _cad.MAX_MESH_FACES
"""Largest face count accepted."""
MESH_SUFFIXES = CAD_SUFFIXES
"""Mesh and CAD file types accepted (STEP through cascadio)."""


def _as_trimesh(mesh: object) -> trimesh.Trimesh:
    assert isinstance(mesh, trimesh.Trimesh)
    return mesh


def _fuselage_section() -> trimesh.Trimesh:
    arc = np.radians(np.linspace(-HOLE_ARC_DEG, HOLE_ARC_DEG, 49))
    r_in, r_out = FUSELAGE_RADIUS_M, FUSELAGE_RADIUS_M + SKIN_THICKNESS_M
    ys = (-0.5 * FUSELAGE_LENGTH_M, 0.5 * FUSELAGE_LENGTH_M)
    verts = []
    for r in (r_in, r_out):
        for y in ys:
            verts += [(-r * math.cos(a), y, r * math.sin(a)) for a in arc]
    verts_arr = np.array(verts)
    n = len(arc)
    faces = []

    def idx(ring: int, k: int) -> int:
        return ring * n + k

    for k in range(n - 1):  # rings: 0 inner/y-, 1 inner/y+, 2 outer/y-, 3 outer/y+
        for a, b in ((0, 1), (3, 2), (2, 0), (1, 3)):
            faces += [
                (idx(a, k), idx(b, k), idx(b, k + 1)),
                (idx(a, k), idx(b, k + 1), idx(a, k + 1)),
            ]
    for k in (0, n - 1):
        faces += [(idx(0, k), idx(2, k), idx(3, k)), (idx(0, k), idx(3, k), idx(1, k))]
    return trimesh.Trimesh(verts_arr, np.array(faces), process=True)


HOLE_PROUD_M = 0.003
"""The hole discs stand this far out of each face of the skin (seen from either side)."""


def _junction_holes() -> trimesh.Trimesh:
    """One dark disc per hole through the skin (radii ``R`` to ``R + t``), proud of both faces."""
    parts = []
    height = SKIN_THICKNESS_M + 2 * HOLE_PROUD_M
    for p, nrm in zip(hole_positions_local(), hole_normals_local(), strict=True):
        disc = trimesh.creation.cylinder(radius=HOLE_RADIUS_M, height=height, sections=20)
        disc.apply_transform(trimesh.geometry.align_vectors([0, 0, 1], nrm))
        disc.apply_translation(p + 0.5 * SKIN_THICKNESS_M * nrm)
        parts.append(disc)
    return _as_trimesh(trimesh.util.concatenate(parts))


def _workbench() -> trimesh.Trimesh:
    top = trimesh.creation.box(extents=[0.7, 1.2, 0.04])
    top.apply_translation([0.0, 0.0, 0.88])
    legs = []
    for x in (-0.3, 0.3):
        for y in (-0.55, 0.55):
            leg = trimesh.creation.box(extents=[0.05, 0.05, 0.86])
            leg.apply_translation([x, y, 0.43])
            legs.append(leg)
    return _as_trimesh(trimesh.util.concatenate([top, *legs]))


BUILTIN_MESHES: dict[str, Callable[[], trimesh.Trimesh]] = {
    "fuselage_section": _fuselage_section,
    "fuselage_junction_holes": _junction_holes,
    "drill": drill_mesh,
    "workbench": _workbench,
    "platform": platform_mesh,
    "foot_markings": foot_markings_mesh,
}
"""Built-in mesh name to its builder."""


def builtin_mesh(name: str) -> trimesh.Trimesh:
    """A built-in mesh by name.

    Raises:
        MeshError: Unknown name (the message lists the built-ins).
    """
    if name not in BUILTIN_MESHES:
        raise MeshError(
            f"unknown built-in mesh {name!r}; built-ins are {', '.join(BUILTIN_MESHES)}"
        )
    return BUILTIN_MESHES[name]()


def check_mesh(mesh: trimesh.Trimesh, what: str) -> trimesh.Trimesh:
    """Accept a mesh only if it has faces, finite vertices and at most :data:`MAX_MESH_FACES` faces."""
    if len(mesh.faces) == 0 or len(mesh.vertices) == 0:
        raise MeshError(f"{what}: the mesh is empty (no faces)")
    if len(mesh.faces) > MAX_MESH_FACES:
        raise MeshError(
            f"{what}: {len(mesh.faces):,} faces; at most {MAX_MESH_FACES:,} are allowed"
        )
    faces = np.asarray(mesh.faces)
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise MeshError(f"{what}: faces must be triangles (n x 3 vertex indices)")
    n_vertices = len(mesh.vertices)
    bad = faces[(faces < 0) | (faces >= n_vertices)]
    if bad.size:
        raise MeshError(
            f"{what}: a face refers to vertex index {int(bad[0])}, but the mesh has "
            f"{n_vertices:,} vertices (indices 0..{n_vertices - 1}); the file is corrupt"
        )
    if not np.all(np.isfinite(mesh.vertices)):
        raise MeshError(f"{what}: the mesh has non-finite vertex coordinates")
    if np.max(np.abs(mesh.vertices)) > 1e4:
        raise MeshError(
            f"{what}: vertices lie more than 10 km from the origin; is the unit metres?"
        )
    return mesh


def mesh_warnings(mesh: trimesh.Trimesh, what: str) -> list[str]:
    """What a valid, displayable mesh may still get wrong, in words (empty when nothing).

    Duplicate vertices are merged first (:func:`app.cad.topology.merge_vertices`), so a closed
    mesh stored triangle by triangle (STL) is not called open. Non-manifold edges (shared by
    more than two faces) and open surfaces are common in CAD exports and draw correctly, so
    they are reported, not refused.
    """
    vertices, faces = merge_vertices(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    topology = edge_topology(faces, len(vertices))
    if topology.non_manifold_edges:
        return [
            f"{what}: {topology.non_manifold_edges:,} edges are shared by more than two faces "
            "(non-manifold); the mesh is shown as it is"
        ]
    if topology.open_edges:
        return [f"{what}: the surface is open (not watertight); the mesh is shown as it is"]
    return []


def load_mesh_bytes(
    data: bytes,
    file_type: str,
    what: str,
    units: UnitChoice = "auto",
    up: UpChoice = "auto",
    file_name: str | None = None,
) -> ImportedCad:
    """Import CAD bytes of type ``file_type`` (see :data:`MESH_SUFFIXES`) through ``import_cad``.

    Args:
        data: The file's content.
        file_type: Its type (``stl``, ``step``, ...).
        what: How error messages name it (e.g. ``upload bracket.stl``).
        units: ``auto`` or a unit.
        up: ``auto``, ``z`` or ``y``.
        file_name: Its file name (a name such as ``part.unitsmm.stl`` hints the unit).

    Raises:
        MeshError: Too large, unsupported type, unparsable, or not a usable mesh; the message
            starts with ``what``.
    """
    suffix = file_type.lower().lstrip(".")
    if f".{suffix}" not in MESH_SUFFIXES:
        raise MeshError(
            f"{what}: unsupported mesh type {suffix!r}; use one of {', '.join(MESH_SUFFIXES)}"
        )
    name = file_name or f"mesh.{suffix}"
    try:
        return import_cad_bytes(data, name, units, up)
    except MeshError as exc:
        message = str(exc)
        if message.startswith(name):
            message = what + message[len(name) :]
        raise MeshError(message) from exc


def resolve_inside(base_dir: Path, relative: str) -> Path:
    """``base_dir / relative``, refusing absolute paths and paths that leave ``base_dir``.

    Raises:
        MeshError: The path is absolute or escapes the folder.
    """
    rel = Path(relative)
    if rel.is_absolute() or relative.startswith(("/", "\\")) or ":" in relative:
        raise MeshError(f"mesh path {relative!r} must be relative to the scenario's folder")
    base = base_dir.resolve()
    target = (base / rel).resolve()
    if target != base and base not in target.parents:
        raise MeshError(f"mesh path {relative!r} leaves the scenario's folder {base}")
    return target


def load_mesh_file(
    base_dir: Path, relative: str, units: UnitChoice = "auto", up: UpChoice = "auto"
) -> ImportedCad:
    """Import a mesh file named relative to ``base_dir`` (size-checked before it is read).

    Imports are remembered per file and options (:func:`app.cad.import_cad_cached`).

    Raises:
        MeshError: A path outside the folder, a missing file, or a file ``import_cad`` refuses.
    """
    path = resolve_inside(base_dir, relative)
    if not path.is_file():
        raise MeshError(f"mesh file {relative!r} not found in {base_dir.resolve()}")
    try:
        return import_cad_cached(path, units, up)
    except MeshError as exc:
        message = str(exc)
        if message.startswith(f"{path.name}: "):
            message = message[len(path.name) + 2 :]
        raise MeshError(f"mesh file {relative!r}: {message}") from exc


__all__ = [
    "BUILTIN_MESHES",
    "DRILL_TIP_FROM_GRIP_M",
    "FUSELAGE_POSITION_M",
    "FUSELAGE_RADIUS_M",
    "HOLE_ARC_DEG",
    "HOLE_SPACING_DEG",
    "MAX_MESH_BYTES",
    "MAX_MESH_FACES",
    "MESH_SUFFIXES",
    "CadWarning",
    "ImportedCad",
    "MeshError",
    "builtin_mesh",
    "check_mesh",
    "hole_angles_deg",
    "hole_normals_local",
    "hole_positions_local",
    "import_cad",
    "load_mesh_bytes",
    "load_mesh_file",
    "mesh_warnings",
    "resolve_inside",
]
