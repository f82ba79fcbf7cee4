"""From the scenario's schedule (timing) and a joint's torque to a fatigue schedule."""

from __future__ import annotations

import numpy as np

from app.scenario.schema import ContinuousSchedule, CyclesSchedule, SegmentSchedule, SegmentSpec
from fatigue import RestSegment, Schedule, WorkSegment

ScheduleLike = CyclesSchedule | ContinuousSchedule | SegmentSchedule


def timing_segments(spec: ScheduleLike) -> list[SegmentSpec]:
    """The schedule as a flat list of work/rest segments (work carries a load fraction)."""
    if isinstance(spec, CyclesSchedule):
        out = []
        for _ in range(spec.n_cycles):
            out.append(SegmentSpec(kind="work", duration_s=spec.work_s))
            if spec.rest_s > 0:
                out.append(SegmentSpec(kind="rest", duration_s=spec.rest_s))
        return out
    if isinstance(spec, ContinuousSchedule):
        return [SegmentSpec(kind="work", duration_s=spec.duration_s)]
    return list(spec.segments)


def torque_schedule(spec: ScheduleLike, torque_Nm: float | np.ndarray) -> Schedule:
    """Work segments held at ``torque_Nm * load_fraction``; the model divides by strength.

    A zero torque (the joint carries nothing) is replaced by a tiny one so the schedule stays
    valid; its fatigue is then nil.
    """
    torque = np.maximum(np.abs(np.asarray(torque_Nm, dtype=float)), 1e-9)
    segments: list[WorkSegment | RestSegment] = []
    for seg in timing_segments(spec):
        if seg.kind == "work":
            load = torque * seg.load_fraction
            segments.append(
                WorkSegment(
                    duration_s=seg.duration_s, torque_Nm=float(load) if load.ndim == 0 else load
                )
            )
        else:
            segments.append(RestSegment(duration_s=seg.duration_s))
    return Schedule(segments=tuple(segments))


def load_line(spec: ScheduleLike, relative_load: float, t_s: np.ndarray) -> np.ndarray:
    """Relative load against time: the work segments' load, 0 at rest and after the end."""
    out = np.zeros_like(t_s, dtype=float)
    start = 0.0
    for seg in timing_segments(spec):
        end = start + seg.duration_s
        if seg.kind == "work":
            out[(t_s >= start) & (t_s < end)] = relative_load * seg.load_fraction
        start = end
    return out


def curve_times(spec: ScheduleLike, n: int = 241) -> np.ndarray:
    """Sample times over the schedule, including every segment boundary (both sides)."""
    total = sum(s.duration_s for s in timing_segments(spec))
    edges = np.cumsum([0.0] + [s.duration_s for s in timing_segments(spec)])
    eps = 1e-6 * max(total, 1.0)
    times = np.concatenate([np.linspace(0.0, total, n), edges, np.clip(edges - eps, 0.0, None)])
    return np.unique(times)
