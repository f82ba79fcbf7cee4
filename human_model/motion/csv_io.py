"""Joint-angle CSV: read with validation, write so that export -> import is bit-exact.

Format (comma separated, one header line, one line per frame; lines starting with ``#`` and
blank lines are ignored)::

    t_s,waist_flexion_rad,...,l_ankle_dorsiflexion_rad[,pelvis_x_m,pelvis_y_m,pelvis_z_m,
    pelvis_qw,pelvis_qx,pelvis_qy,pelvis_qz]

* ``t_s``: time in seconds, strictly increasing (required).
* one column per DOF, named with the model's DOF names (README table) and a unit suffix,
  ``<dof>_deg`` or ``<dof>_rad``; a plain ``<dof>`` needs ``units="deg"`` or ``units="rad"``.
  DOF without a column keep their neutral angle (a warning says which).
* optional pelvis columns: position ``pelvis_x_m, pelvis_y_m, pelvis_z_m`` (all three) and/or
  orientation ``pelvis_qw, pelvis_qx, pelvis_qy, pelvis_qz`` (all four, viser's wxyz order).

Angles outside their joint limits are either projected onto the limit with one warning per
DOF (``limits="clamp"``, the default) or refused with :class:`JointLimitError` naming the row,
the column and the allowed range (``limits="refuse"``).

Export writes radians with ``repr`` floats (the shortest string that parses back to the same
double), so ``read_joint_csv(write_joint_csv(traj))`` reproduces every array bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Literal

import numpy as np

from ..model import HumanModel
from ..skeleton import dof_specs
from .errors import JointLimitError, MotionFileError
from .trajectory import JointTrajectory

MAX_CSV_BYTES = 50 * 1024 * 1024
"""Largest CSV accepted, bytes (50 MB, about 10 h of 28 DOF at 30 Hz)."""
MAX_CSV_ROWS = 2_000_000
"""Largest number of data rows accepted."""
PELVIS_POSITION_COLUMNS = ("pelvis_x_m", "pelvis_y_m", "pelvis_z_m")
PELVIS_ORIENTATION_COLUMNS = ("pelvis_qw", "pelvis_qx", "pelvis_qy", "pelvis_qz")
Units = Literal["deg", "rad"]
LimitPolicy = Literal["clamp", "refuse"]


def _read_source(source: str | Path, max_bytes: int) -> tuple[str, str]:
    """(text, name): a ``Path`` or a one-line string is a file name, other strings are content."""
    if isinstance(source, Path) or ("\n" not in source and "," not in source):
        path = Path(source)
        try:
            size = path.stat().st_size
        except OSError as exc:
            raise MotionFileError(f"cannot read the file: {exc.strerror}", str(path)) from None
        if size > max_bytes:
            raise MotionFileError(
                f"file is {size} bytes; the limit is {max_bytes} bytes", str(path)
            )
        try:
            return path.read_text(encoding="utf-8"), str(path)
        except UnicodeDecodeError:
            raise MotionFileError("file is not UTF-8 text", str(path)) from None
    if len(source.encode("utf-8")) > max_bytes:
        raise MotionFileError(f"text is larger than the limit of {max_bytes} bytes")
    return source, "<text>"


def _column_meaning(
    name: str, dof_set: set[str], units: Units | None, src: str, line: int, index: int
) -> tuple[str, float]:
    """(DOF name, factor to radians) of a DOF column header."""
    for suffix, factor, unit in (("_deg", math.pi / 180.0, "deg"), ("_rad", 1.0, "rad")):
        if name.endswith(suffix) and name[: -len(suffix)] in dof_set:
            if units is not None and units != unit:
                raise MotionFileError(
                    f"header {name!r} says {unit} but units={units!r} was given; drop the "
                    "option or the suffix",
                    src,
                    line,
                    index + 1,
                )
            return name[: -len(suffix)], factor
    if name in dof_set:
        if units is None:
            raise MotionFileError(
                f"header {name!r} has no unit; name it {name}_deg or {name}_rad, or pass "
                "units='deg' or units='rad'",
                src,
                line,
                index + 1,
            )
        return name, (math.pi / 180.0 if units == "deg" else 1.0)
    raise MotionFileError(
        f"unknown column {name!r}; allowed: t_s, <dof>_deg or <dof>_rad for the model's DOF "
        f"({', '.join(sorted(dof_set))}), {', '.join(PELVIS_POSITION_COLUMNS)}, "
        f"{', '.join(PELVIS_ORIENTATION_COLUMNS)}",
        src,
        line,
        index + 1,
    )


def read_joint_csv(
    source: str | Path,
    units: Units | None = None,
    limits: LimitPolicy = "clamp",
    human: HumanModel | None = None,
    *,
    max_bytes: int = MAX_CSV_BYTES,
    max_rows: int = MAX_CSV_ROWS,
) -> tuple[JointTrajectory, list[str]]:
    """Parse a joint-angle CSV into a :class:`JointTrajectory` and a list of warnings.

    Args:
        source: A ``Path``, a file name (a string without commas or newlines) or CSV text.
        units: Units of DOF columns without a suffix: ``"deg"`` or ``"rad"``.
        limits: ``"clamp"`` projects out-of-limit angles onto the limit and warns once per
            DOF (frames affected, largest excess in degrees); ``"refuse"`` raises.
        human: The model whose DOF limits apply (the skeleton table's limits when omitted;
            today every subject shares them).
        max_bytes: Largest file accepted.
        max_rows: Largest number of data rows accepted.

    Raises:
        MotionFileError: Unreadable or too large file, unknown, duplicate or incomplete
            columns, a cell that is not a finite number (row and column named), a wrong
            number of cells, time not strictly increasing, or no data rows.
        JointLimitError: With ``limits="refuse"``, the first out-of-limit angle.
    """
    if units not in (None, "deg", "rad"):
        raise MotionFileError(f"units must be 'deg', 'rad' or None, got {units!r}")
    if limits not in ("clamp", "refuse"):
        raise MotionFileError(f"limits must be 'clamp' or 'refuse', got {limits!r}")
    text, src = _read_source(source, max_bytes)
    specs = human.dofs if human is not None else dof_specs()
    dof_index = {s.name: i for i, s in enumerate(specs)}
    lines = [
        (n, raw.strip())
        for n, raw in enumerate(text.splitlines(), start=1)
        if raw.strip() and not raw.lstrip().startswith("#")
    ]
    if not lines:
        raise MotionFileError("no header line; the first line must name the columns", src)
    header_line, header_text = lines[0]
    header = [h.strip() for h in header_text.split(",")]
    seen: dict[str, int] = {}
    for i, name in enumerate(header):
        if name in seen:
            raise MotionFileError(
                f"column {name!r} appears twice (columns {seen[name] + 1} and {i + 1})",
                src,
                header_line,
                i + 1,
            )
        seen[name] = i
    if "t_s" not in seen:
        raise MotionFileError("no time column; the header must contain 't_s'", src, header_line)
    pelvis_names = set(PELVIS_POSITION_COLUMNS) | set(PELVIS_ORIENTATION_COLUMNS)
    dof_cols: dict[int, tuple[int, float]] = {}  # csv column -> (dof index, factor)
    covered: dict[str, str] = {}
    for i, name in enumerate(header):
        if name == "t_s" or name in pelvis_names:
            continue
        dof, factor = _column_meaning(name, set(dof_index), units, src, header_line, i)
        if dof in covered:
            raise MotionFileError(
                f"DOF {dof!r} has two columns ({covered[dof]!r} and {name!r})",
                src,
                header_line,
                i + 1,
            )
        covered[dof] = name
        dof_cols[i] = (dof_index[dof], factor)
    for group in (PELVIS_POSITION_COLUMNS, PELVIS_ORIENTATION_COLUMNS):
        present = [c for c in group if c in seen]
        if present and len(present) != len(group):
            missing = [c for c in group if c not in seen]
            raise MotionFileError(
                f"pelvis columns must come as a complete group; missing {', '.join(missing)}",
                src,
                header_line,
            )
    rows = lines[1:]
    if not rows:
        raise MotionFileError("no data rows after the header", src, header_line)
    if len(rows) > max_rows:
        raise MotionFileError(f"{len(rows)} data rows; the limit is {max_rows}", src)
    table = np.empty((len(rows), len(header)))
    for r, (line_no, row_text) in enumerate(rows):
        cells = row_text.split(",")
        if len(cells) != len(header):
            raise MotionFileError(
                f"{len(cells)} cells but the header has {len(header)} columns", src, line_no
            )
        for c, cell in enumerate(cells):
            try:
                value = float(cell)
            except ValueError:
                raise MotionFileError(
                    f"{cell.strip()!r} is not a number", src, line_no, header[c]
                ) from None
            if not math.isfinite(value):
                raise MotionFileError(
                    f"{cell.strip()!r} is not finite; NaN and infinity are not allowed",
                    src,
                    line_no,
                    header[c],
                )
            table[r, c] = value
    t = table[:, seen["t_s"]]
    steps = np.diff(t)
    if np.any(steps <= 0.0):
        r = int(np.argmax(steps <= 0.0)) + 1
        raise MotionFileError(
            f"time must be strictly increasing; t_s = {t[r]!r} follows {t[r - 1]!r}",
            src,
            rows[r][0],
            "t_s",
        )
    warnings: list[str] = []
    angles = np.tile([s.neutral_rad for s in specs], (len(rows), 1))
    for c, (j, factor) in dof_cols.items():
        angles[:, j] = table[:, c] if factor == 1.0 else table[:, c] * factor
    missing_dofs = [s.name for s in specs if s.name not in covered]
    if missing_dofs:
        warnings.append(
            f"{src}: no column for {', '.join(missing_dofs)}; these DOF keep their neutral angle"
        )
    angles = _apply_limits(angles, specs, limits, src, rows, header, dof_cols, warnings)
    position = None
    orientation = None
    if "pelvis_x_m" in seen:
        position = table[:, [seen[c] for c in PELVIS_POSITION_COLUMNS]]
    if "pelvis_qw" in seen:
        orientation = table[:, [seen[c] for c in PELVIS_ORIENTATION_COLUMNS]]
        norms = np.linalg.norm(orientation, axis=1)
        if np.any(norms < 1e-9):
            r = int(np.argmax(norms < 1e-9))
            raise MotionFileError(
                "pelvis quaternion is zero; give a unit quaternion (w, x, y, z)",
                src,
                rows[r][0],
                "pelvis_qw",
            )
    return JointTrajectory(t, angles, position, orientation), warnings


def _apply_limits(
    angles: np.ndarray,
    specs: Sequence,
    limits: LimitPolicy,
    src: str,
    rows: list[tuple[int, str]],
    header: list[str],
    dof_cols: dict[int, tuple[int, float]],
    warnings: list[str],
) -> np.ndarray:
    """Clamp (with one warning per DOF) or refuse angles outside ``[lower_rad, upper_rad]``."""
    lo = np.array([s.lower_rad for s in specs])
    hi = np.array([s.upper_rad for s in specs])
    outside = (angles < lo) | (angles > hi)
    if not outside.any():
        return angles
    column_of = {j: header[c] for c, (j, _) in dof_cols.items()}
    if limits == "refuse":
        r, j = (int(x) for x in np.argwhere(outside)[0])
        raise JointLimitError(
            f"{specs[j].name} = {math.degrees(angles[r, j]):.6g} deg is outside its limits "
            f"[{math.degrees(lo[j]):.6g}, {math.degrees(hi[j]):.6g}] deg (limits='refuse'; "
            "use limits='clamp' to project it onto the limit)",
            src,
            rows[r][0],
            column_of.get(j, specs[j].name),
        )
    for col in (int(c) for c in np.flatnonzero(outside.any(axis=0))):
        excess = np.maximum(lo[col] - angles[:, col], angles[:, col] - hi[col]).max()
        first = int(np.argmax(outside[:, col]))
        warnings.append(
            f"{src}: {specs[col].name} outside its limits [{math.degrees(lo[col]):.6g}, "
            f"{math.degrees(hi[col]):.6g}] deg in {int(outside[:, col].sum())} frames (first at "
            f"line {rows[first][0]}, largest excess {math.degrees(excess):.4g} deg); clamped to "
            "the limit"
        )
    return np.clip(angles, lo, hi)


def write_joint_csv(
    traj: JointTrajectory, units: Units = "rad", *, with_pelvis: bool = True
) -> str:
    """CSV text of a trajectory in the format :func:`read_joint_csv` reads.

    Floats are written with ``repr`` (shortest round-trip form), so with ``units="rad"`` the
    import reproduces ``t_s``, the angles and the pelvis columns bit for bit. ``units="deg"``
    writes ``degrees(angle)``; reading it back multiplies by ``pi/180`` and agrees to about
    one ulp, not bit for bit.

    Args:
        traj: The trajectory.
        units: ``"rad"`` (exact round trip) or ``"deg"``.
        with_pelvis: Write the pelvis columns the trajectory has.
    """
    if units not in ("deg", "rad"):
        raise MotionFileError(f"units must be 'deg' or 'rad', got {units!r}")
    names = [s.name for s in dof_specs()]
    header = ["t_s"] + [f"{n}_{units}" for n in names]
    blocks = [traj.t_s[:, None], traj.angles_rad if units == "rad" else np.degrees(traj.angles_rad)]
    if with_pelvis and traj.pelvis_position_m is not None:
        header += list(PELVIS_POSITION_COLUMNS)
        blocks.append(traj.pelvis_position_m)
    if with_pelvis and traj.pelvis_orientation_wxyz is not None:
        header += list(PELVIS_ORIENTATION_COLUMNS)
        blocks.append(traj.pelvis_orientation_wxyz)
    table = np.hstack(blocks)
    out = [",".join(header)]
    out.extend(",".join(map(repr, row)) for row in table.tolist())
    return "\n".join(out) + "\n"
