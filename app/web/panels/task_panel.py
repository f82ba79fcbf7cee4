"""Task panel: tool mass, thrust, which hand, and the schedule editor."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any

import viser

from app.scenario import Scenario

from ..edits import (
    CYCLES_RANGE,
    THRUST_RANGE_N,
    TOOL_MASS_RANGE_KG,
    schedule_numbers,
    segments_text,
    thrust_N,
    tool_hand,
    with_cycles,
    with_schedule_kind,
    with_segments_text,
    with_thrust,
    with_tool_hand,
    with_tool_mass,
)
from .common import EditContext, Field, sync_fields


class TaskPanel:
    """The task's controls (values validated and clamped by :mod:`app.web.edits`)."""

    def __init__(self, gui: viser.GuiApi, ctx: EditContext) -> None:
        self.ctx = ctx
        self.tool_mass = gui.add_number(
            "Tool mass (kg)",
            initial_value=0.0,
            min=TOOL_MASS_RANGE_KG[0],
            max=TOOL_MASS_RANGE_KG[1],
            step=0.1,
        )
        self.thrust = gui.add_number(
            "Thrust (N)", initial_value=0.0, min=THRUST_RANGE_N[0], max=THRUST_RANGE_N[1], step=1.0
        )
        self.hand = gui.add_dropdown("Tool hand", ("right_hand", "left_hand"))
        self.kind = gui.add_dropdown("Schedule", ("cycles", "continuous", "segments"))
        self.work = gui.add_number("Work (s)", initial_value=60.0, min=1.0, max=86400.0, step=1.0)
        self.rest = gui.add_number("Rest (s)", initial_value=30.0, min=0.0, max=86400.0, step=1.0)
        self.cycles = gui.add_number(
            "Cycles", initial_value=5, min=CYCLES_RANGE[0], max=CYCLES_RANGE[1], step=1
        )
        self.segments = gui.add_text("Segments", initial_value="", multiline=True)
        self.apply_segments = gui.add_button("Apply segments")
        gui.add_markdown(
            "Segments: `work 60, rest 30, work 60 x0.5` (x = fraction of the task's load)."
        )
        self.fields = {
            "tool_mass": Field(
                self.tool_mass,
                lambda s: round(s.task.tool.mass_kg if s.task.tool else 0.0, 3),
            ),
            "thrust": Field(self.thrust, lambda s: round(thrust_N(s), 2)),
            "hand": Field(self.hand, tool_hand),
            "schedule": Field(self.kind, lambda s: s.task.schedule.kind),
            "work_s": Field(self.work, lambda s: round(schedule_numbers(s)[0], 3)),
            "rest_s": Field(self.rest, lambda s: round(schedule_numbers(s)[1], 3)),
            "n_cycles": Field(self.cycles, lambda s: schedule_numbers(s)[2]),
            "segments": Field(self.segments, segments_text),
        }
        self._bind("tool_mass", with_tool_mass)
        self._bind("thrust", with_thrust)
        self._bind("hand", with_tool_hand)
        self._bind("schedule", with_schedule_kind)
        for name in ("work_s", "rest_s", "n_cycles"):
            self.fields[name].handle.on_update(partial(self._cycles, name))
        self.apply_segments.on_click(self._apply_segments)
        self.sync(ctx.state.scenario, None)

    def _bind(self, name: str, edit: Callable[[Scenario, Any], Scenario]) -> None:
        field = self.fields[name]

        def callback(event: viser.GuiEvent) -> None:
            value = event.target.value
            self.ctx.apply(event, lambda s: edit(s, value), f"gui:{name}", field)

        field.handle.on_update(callback)

    def _apply_segments(self, event: viser.GuiEvent) -> None:
        text = self.segments.value
        self.ctx.apply(
            event, lambda s: with_segments_text(s, text), "gui:segments", self.fields["segments"]
        )

    def _cycles(self, name: str, event: viser.GuiEvent) -> None:
        value = event.target.value
        self.ctx.apply(
            event, lambda s: with_cycles(s, name, value), f"gui:schedule.{name}", self.fields[name]
        )

    def sync(self, scenario: Scenario, previous: Scenario | None) -> None:
        """Show the study's task (only the inputs whose value changed since ``previous``)."""
        kind = scenario.task.schedule.kind
        with self.ctx.syncing():
            sync_fields(list(self.fields.values()), scenario, previous)
            self.rest.disabled = kind != "cycles"
            self.cycles.disabled = kind != "cycles"
            self.work.disabled = kind == "segments"
