"""Report sections about the study itself: worker, task, schedule and posture."""

from __future__ import annotations

import math

from app.pipeline.results import Assessment
from app.scenario import Scenario
from app.scenario.schema import (
    ContinuousSchedule,
    CyclesSchedule,
    ScheduleSpec,
    SegmentSchedule,
)

from .markup import (
    esc,
    fmt,
    kv,
    table,
    vec,
)

MAX_SEGMENT_ROWS = 50
"""A custom schedule lists at most this many segments; the rest are counted."""


def worker_section(assessment: Assessment, scenario: Scenario) -> str:
    """The worker: sex, stature, mass, percentiles and fatigue parameters."""
    w, spec = assessment.worker, scenario.worker

    def level(given: float | None, percentile: float | None) -> str:
        if given is not None:
            return "given"
        return f"{percentile if percentile is not None else 50.0:g}th percentile (ANSUR II)"

    r_note = " (assumption, fitted to the paper's Table 2)" if w.recovery_is_assumption else ""
    return kv(
        "worker",
        [
            ("sex", w.sex),
            (
                "stature (m)",
                f"{w.stature_m:.3f} ({level(spec.stature_m, spec.stature_percentile)})",
            ),
            ("mass (kg)", f"{w.mass_kg:.1f} ({level(spec.mass_kg, spec.mass_percentile)})"),
            ("age (years)", f"{spec.age_years:g} (age-dependent strength: shoulder abduction)"),
            ("strength table", w.strength_table),
            ("strength percentile", f"{spec.strength_percentile:g} (z = {w.strength_z:.3f})"),
            (
                "fatigue resistance m (min)",
                f"{w.fatigue_resistance_min:.3f} ({spec.fatigue_resistance_percentile:g}th "
                f"percentile, {w.fatigue_resistance_source})",
            ),
            ("recovery rate R (1/min)", f"{w.recovery_R_per_min:g}{r_note}"),
        ],
    )


def schedule_text(schedule: ScheduleSpec) -> str:
    """One line describing a schedule, with its total duration in seconds."""
    if isinstance(schedule, CyclesSchedule):
        total = schedule.n_cycles * (schedule.work_s + schedule.rest_s)
        return (
            f"{schedule.n_cycles} × ({schedule.work_s:g} s work + {schedule.rest_s:g} s rest), "
            f"{total:g} s in all"
        )
    if isinstance(schedule, ContinuousSchedule):
        return f"{schedule.duration_s:g} s continuous work"
    total = sum(s.duration_s for s in schedule.segments)
    return f"{len(schedule.segments)} custom segments, {total:g} s in all"


def task_section(scenario: Scenario) -> str:
    """The task: targets, tool, hand loads and schedule."""
    task = scenario.task
    parts = ["<h3>Targets</h3>"]
    if task.targets:
        parts.append(
            table(
                "task-targets",
                ("effector", "position (m)", "orientation (w, x, y, z)", "weights (pos, rot)"),
                [
                    (
                        name,
                        vec(t.position_m),
                        vec(t.orientation_wxyz) if t.orientation_wxyz else "free",
                        f"{t.position_weight:g}, {t.orientation_weight:g}",
                    )
                    for name, t in task.targets.items()
                ],
            )
        )
    else:
        parts.append('<p class="note">No targets: the stored or neutral posture is assessed.</p>')
    parts.append("<h3>Tool</h3>")
    if task.tool is not None:
        tool = task.tool
        parts.append(
            kv(
                "task-tool",
                [
                    ("name", tool.name),
                    ("mass (kg)", f"{tool.mass_kg:g}"),
                    ("hand", tool.hand),
                    ("centre of mass from the grip (m, hand frame)", vec(tool.com_offset_m)),
                ],
            )
        )
    else:
        parts.append('<p class="note">No tool.</p>')
    parts.append("<h3>Hand loads (exerted on the environment, world axes)</h3>")
    if task.hand_loads:
        parts.append(
            table(
                "task-loads",
                ("effector", "force (N)", "moment (N·m)"),
                [(h.effector, vec(h.force_N, 1), vec(h.moment_Nm, 2)) for h in task.hand_loads],
            )
        )
    else:
        parts.append('<p class="note">No hand loads.</p>')
    parts.append(f'<h3>Schedule</h3><p id="schedule">{esc(schedule_text(task.schedule))}</p>')
    if isinstance(task.schedule, SegmentSchedule):
        segs = task.schedule.segments
        parts.append(
            table(
                "task-segments",
                ("#", "kind", "duration (s)", "load fraction"),
                [
                    (i + 1, s.kind, f"{s.duration_s:g}", f"{s.load_fraction:g}")
                    for i, s in enumerate(segs[:MAX_SEGMENT_ROWS])
                ],
            )
        )
        if len(segs) > MAX_SEGMENT_ROWS:
            parts.append(f'<p class="note">… and {len(segs) - MAX_SEGMENT_ROWS} more segments.</p>')
    if task.motion is not None:
        parts.append(
            f'<p class="note">The scenario references the recorded motion '
            f"<code>{esc(task.motion.file)}</code>; its analysis over time is in "
            "<code>workstation-designer analyze</code>; the report lists its warnings "
            "(codes starting <code>motion_</code> and <code>quasi_static</code>).</p>"
        )
    objects = scenario.workstation.objects
    if objects:
        parts.append("<h3>Workstation</h3>")
        parts.append(
            table(
                "workstation",
                ("object", "mesh", "position (m)", "scale"),
                [
                    (o.name, o.builtin or o.file or "", vec(o.position_m), f"{o.scale:g}")
                    for o in objects
                ],
            )
        )
    return "\n".join(parts)


def ik_error_m(assessment: Assessment) -> float | None:
    """Largest position residual of an IK target (m), or None without IK targets."""
    residuals = assessment.posture.residuals or {}
    errors = [r.position_m for r in residuals.values() if r.role == "target"]
    return max(errors) if errors else None


def posture_section(assessment: Assessment) -> str:
    """Where the posture came from and how well the targets were met."""
    p = assessment.posture
    err = ik_error_m(assessment)
    pairs: list[tuple[str, object]] = [("source", p.source)]
    if p.solved:
        pairs += [
            ("IK converged", "yes" if p.converged else "no"),
            ("iterations", p.iterations),
        ]
    pairs.append(("largest target error (mm)", fmt(err * 1e3, 2) if err is not None else "–"))
    if p.locked_dofs:
        pairs.append(("locked joints (held at their set angle)", ", ".join(p.locked_dofs)))
    pairs.append(("pelvis position (m)", vec(p.pelvis_position_m)))
    parts = [kv("posture", pairs)]
    residuals = p.residuals
    if residuals:
        parts.append(
            table(
                "ik-residuals",
                ("effector", "role", "position error (mm)", "rotation error (deg)"),
                [
                    (
                        name,
                        r.role,
                        fmt(r.position_m * 1e3, 3),
                        fmt(math.degrees(r.rotation_rad), 3),
                    )
                    for name, r in residuals.items()
                ],
                numeric=(2, 3),
            )
        )
    return "\n".join(parts)
