"""Reading the shipped CSV data tables under ``assets/data``."""

from __future__ import annotations

import csv
from functools import cache
from pathlib import Path

from .errors import DataTableError

DATA_DIR = Path(__file__).resolve().parent.parent / "assets" / "data"
"""Folder of the data tables; every literature number there carries a ``source`` column."""


@cache
def read_table(name: str) -> tuple[dict[str, str], ...]:
    """Read ``assets/data/<name>`` as a tuple of row dicts (cached, read-only use).

    Args:
        name: File name inside the data folder, e.g. ``"deleva_1996_segments.csv"``.

    Raises:
        DataTableError: The file is missing, empty, or has no ``source`` column.
    """
    path = DATA_DIR / name
    if not path.is_file():
        raise DataTableError(f"data table {path} is missing; reinstall the package")
    with path.open(newline="", encoding="utf-8") as fh:
        rows = tuple(csv.DictReader(fh))
    if not rows:
        raise DataTableError(f"data table {path} has no rows")
    if "source" not in rows[0]:
        raise DataTableError(f"data table {path} has no 'source' column; every table needs one")
    return rows


def as_float(row: dict[str, str], column: str, table: str) -> float:
    """Parse one numeric cell, naming the table, column and row on failure."""
    try:
        return float(row[column])
    except (KeyError, ValueError) as exc:
        raise DataTableError(
            f"{table}: column {column!r} of row {row} is not a number ({exc})"
        ) from exc
