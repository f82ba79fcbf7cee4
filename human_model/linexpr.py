"""Linear length expressions used by the skeleton tables, e.g. ``"lower_trunk + mid_trunk"``.

A table cell holds a sum of terms; each term is a number, a length symbol, or
``number*symbol``. Symbols are the body dimensions of :class:`~human_model.segments.BodyDimensions`
(metres). Evaluation is ``sum(coeff_i * length[symbol_i]) + constant``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from .errors import DataTableError

LinExpr = dict[str, float]
"""Symbol to coefficient; the key ``""`` holds the constant term (metres)."""

_TERM = re.compile(
    r"\s*([+-])?\s*(?:(\d+(?:\.\d*)?(?:e[+-]?\d+)?)\s*\*?\s*)?([a-z_][a-z0-9_]*)?\s*"
)


def parse(text: str) -> LinExpr:
    """Parse ``"a*sym + b*sym - c"`` into a :data:`LinExpr`.

    Raises:
        DataTableError: The text is not a sum of such terms.
    """
    expr: LinExpr = {}
    text = text.strip()
    if text in ("", "0"):
        return expr
    pos = 0
    while pos < len(text):
        match = _TERM.match(text, pos)
        if (
            match is None
            or match.end() == pos
            or (match.group(2) is None and match.group(3) is None)
        ):
            raise DataTableError(f"cannot parse length expression {text!r} at character {pos}")
        sign = -1.0 if match.group(1) == "-" else 1.0
        coeff = float(match.group(2)) if match.group(2) is not None else 1.0
        symbol = match.group(3) or ""
        expr[symbol] = expr.get(symbol, 0.0) + sign * coeff
        pos = match.end()
    return {k: v for k, v in expr.items() if v != 0.0}


def format_expr(expr: LinExpr) -> str:
    """Inverse of :func:`parse`: a canonical text with symbols sorted by name."""
    parts: list[str] = []
    for symbol in sorted(expr):
        coeff = expr[symbol]
        if coeff == 0.0:
            continue
        mag = abs(coeff)
        body = f"{mag:g}" if symbol == "" else (symbol if mag == 1.0 else f"{mag:g}*{symbol}")
        parts.append(("- " if coeff < 0 else "+ ") + body)
    if not parts:
        return "0"
    text = " ".join(parts)
    return text[2:] if text.startswith("+ ") else "-" + text[2:]


def evaluate(expr: LinExpr, lengths_m: Mapping[str, float]) -> float:
    """Value of the expression in metres, given the body dimensions.

    Raises:
        DataTableError: The expression names a symbol that is not a body dimension.
    """
    total = 0.0
    for symbol, coeff in expr.items():
        if symbol == "":
            total += coeff
            continue
        if symbol not in lengths_m:
            raise DataTableError(
                f"unknown length symbol {symbol!r}; known: {', '.join(sorted(lengths_m))}"
            )
        total += coeff * lengths_m[symbol]
    return total


def add(a: LinExpr, b: LinExpr, scale: float = 1.0) -> LinExpr:
    """``a + scale * b``, dropping zero terms."""
    out = dict(a)
    for k, v in b.items():
        out[k] = out.get(k, 0.0) + scale * v
    return {k: v for k, v in out.items() if abs(v) > 1e-12}
