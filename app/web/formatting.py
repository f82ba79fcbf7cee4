"""Turning assessment numbers into text and colours for the UI (no ergonomics math here)."""

from __future__ import annotations

import math
from collections.abc import Iterable

from app.pipeline.results import Assessment, DofResult, JointFatigue, PopulationResult

LOAD_BUCKETS: tuple[tuple[float, tuple[int, int, int], str], ...] = (
    (0.15, (80, 170, 100), "below 15 %"),
    (0.30, (205, 200, 70), "15 to 30 %"),
    (0.45, (235, 140, 50), "30 to 45 %"),
    (0.60, (215, 50, 40), "45 to 60 %"),
    (math.inf, (140, 20, 60), "60 % and above"),
)
"""Upper bound of relative load (fraction of strength), display colour, legend text."""
HIGHLIGHT_RELATIVE_LOAD = 0.30
"""Results rows at or above this fraction of strength are highlighted."""
HIGHLIGHT_PERCENT_CAPABLE = 90.0
"""Results rows below this share of capable workers are highlighted."""


def load_bucket(relative_load: float) -> int:
    """Index into :data:`LOAD_BUCKETS` of a relative load (non-finite counts as the top one)."""
    if not math.isfinite(relative_load):
        return len(LOAD_BUCKETS) - 1
    for i, (upper, _rgb, _text) in enumerate(LOAD_BUCKETS):
        if relative_load < upper:
            return i
    return len(LOAD_BUCKETS) - 1


def bucket_colour(bucket: int) -> tuple[int, int, int]:
    """RGB colour of a load bucket."""
    return LOAD_BUCKETS[bucket][1]


def legend_markdown() -> str:
    """The colour legend of segment loads, as HTML-in-markdown swatches."""
    items = [
        f'<span style="color:rgb{rgb};font-size:1.2em">&#9632;</span> {text}'
        for _upper, rgb, text in LOAD_BUCKETS
    ]
    return "**Load (% of strength)**: " + " &nbsp; ".join(items)


def endurance_text(endurance_s: float) -> str:
    """``completes the task`` for infinite endurance, else ``fails at N s``."""
    if math.isinf(endurance_s):
        return "completes the task"
    return f"fails at {endurance_s:.0f} s"


def group_loads(dofs: Iterable[DofResult]) -> dict[str, float]:
    """Highest relative load of each anatomical joint (group)."""
    out: dict[str, float] = {}
    for row in dofs:
        out[row.group] = max(out.get(row.group, 0.0), row.relative_load)
    return out


def summary_markdown(assessment: Assessment, solve_ms: float, pending_population: bool) -> str:
    """One-paragraph headline: the most loaded joint's endurance, balance and solve time."""
    if assessment.joints:
        top = assessment.joints[0]
        head = (
            f"**{top.joint}** at {top.relative_load * 100:.0f} % of strength: "
            f"**{endurance_text(top.ma.endurance_s)}** (Ma)"
        )
    else:
        head = "No loaded joint."
    balance = "balanced" if assessment.balance.get("inside_support") else "**not balanced**"
    pop = " · population updating…" if pending_population else ""
    return f"{head}  \n{balance} · solve {solve_ms:.0f} ms{pop}"


def _fmt(x: float, digits: int = 1) -> str:
    return f"{x:.{digits}f}" if math.isfinite(x) else "–"


def dof_table_markdown(dofs: Iterable[DofResult]) -> str:
    """Results table, most loaded first; rows over the thresholds are marked and bold.

    Columns: DOF, torque (N·m), the worker's strength (N·m), % of strength, % capable.
    """
    rows = sorted(dofs, key=lambda r: r.relative_load, reverse=True)
    lines = [
        "| DOF | N·m | strength N·m | % str. | % capable |",
        "|---|---:|---:|---:|---:|",
    ]
    for r in rows:
        cells = [
            r.name,
            _fmt(r.torque_Nm),
            _fmt(r.worker_strength_Nm, 0),
            _fmt(r.relative_load * 100.0, 0),
            _fmt(r.percent_capable, 0),
        ]
        if (
            r.relative_load >= HIGHLIGHT_RELATIVE_LOAD
            or r.percent_capable < HIGHLIGHT_PERCENT_CAPABLE
        ):
            cells = [f"**{c}**" for c in cells]
            cells[0] = "⚠" + cells[0]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def balance_markdown(balance: dict) -> str:
    """Balance: centre of mass, centre of pressure, inside the support polygon or not."""
    com = balance.get("com_m") or [math.nan] * 3
    inside = balance.get("inside_support")
    cop = balance.get("cop_m")
    cop_text = "–" if cop is None else f"({cop[0]:.2f}, {cop[1]:.2f}) m"
    return (
        f"**Balance**: {'inside' if inside else '**outside**'} the support polygon · "
        f"centre of mass ({com[0]:.2f}, {com[1]:.2f}, {com[2]:.2f}) m · "
        f"centre of pressure {cop_text}"
    )


def low_back_markdown(low_back: dict) -> str:
    """Low back: compression against the NIOSH action limit, shear and moments."""
    over = low_back.get("above_action_limit")
    return (
        f"**Low back (L4/L5)**: compression {low_back.get('compression_N', math.nan):.0f} N "
        f"({'**above**' if over else 'below'} the NIOSH action limit of "
        f"{low_back.get('niosh_action_limit_N', math.nan):.0f} N) · shear "
        f"{low_back.get('shear_N', math.nan):.0f} N · flexion moment "
        f"{low_back.get('flexion_moment_Nm', math.nan):.1f} N·m"
    )


def warnings_markdown(assessment: Assessment) -> str:
    """Warnings as a bullet list (empty string when there are none)."""
    if not assessment.warnings:
        return ""
    return "\n".join(f"- {w.message}" for w in assessment.warnings)


def fatigue_markdown(joint: JointFatigue) -> str:
    """Endurance of one joint with both fatigue models."""
    return (
        f"**{joint.joint}** ({joint.dof}, {joint.relative_load * 100:.0f} % of strength): "
        f"Ma **{endurance_text(joint.ma.endurance_s)}**, "
        f"three-compartment **{endurance_text(joint.three_compartment.endurance_s)}**"
    )


def population_markdown(population: PopulationResult) -> str:
    """Share of the population who complete the task."""
    return (
        f"**{population.percent_complete:.1f} %** of {population.n_workers:,} workers complete "
        f"the task ({population.joint}, {population.dof})."
    )


def subgroups_markdown(population: PopulationResult) -> str:
    """The 81-subgroup worker-selection table."""
    lines = [
        "| height | weight | strength | fatigue res. | % strength | endurance |",
        "|---|---|---|---|---:|---|",
    ]
    for s in population.subgroups:
        lines.append(
            f"| {s.height} | {s.weight} | {s.strength} | {s.fatigue_resistance} | "
            f"{s.relative_load * 100:.0f} | {endurance_text(s.endurance_s)} |"
        )
    return "\n".join(lines)
